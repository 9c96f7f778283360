"""Noticing values dropped from variables: handles (publishers, subscriptions) to close.

A live update re-initialises or removes variables, a restart re-initialises all of them, a
stopped instance takes its variables with it, and a block may take a handle out of a list.
`Holdings` compares, after each step, update and restart, which values of the watched types
the variables still hold, and tells its listeners about those no variable holds any more
(each once). A value counts as held when a variable holds it directly or inside lists,
tuples, sets, dicts (keys and values) and the attributes of plain objects, up to `DEPTH`
levels down and `BUDGET` values per check (a container too big for what is left of the
budget is not looked into). A walk cut short releases nothing it did not see: a handle is
never closed while it may still be held; one only ever kept too deep or in too big a
container is closed when the run ends.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from types import FunctionType, MethodType, ModuleType
from typing import Any

Listener = Callable[[Any], None]

DEPTH = 4  # levels below the variable: a handle in a dict of lists of objects is found
BUDGET = 10_000  # values looked at per check, so a variable holding a big list stays cheap
_ATOMS = (int, float, complex, str, bytes, bool, type(None), range)
_OPAQUE = (type, ModuleType, FunctionType, MethodType)


class Holdings:
    """The watched values the variables hold, by identity; costs nothing with no listener."""

    def __init__(self) -> None:
        self._listeners: list[tuple[tuple[type, ...], Listener]] = []
        self._held: dict[int, Any] = {}
        self._opaque: tuple[type, ...] = _OPAQUE
        #: Is anyone listening? A plain attribute: the interpreter reads it after every step.
        self.active = False

    def listen(self, types: tuple[type, ...], listener: Listener,
               scopes: Iterable[dict[str, Any]],
               opaque: tuple[type, ...] = ()) -> Callable[[], None]:
        """Call `listener(value)` when a value of one of `types` leaves every variable.

        Values of `opaque` types are not looked into (an object that keeps every handle it
        made, for instance, would otherwise hold them all)."""
        entry = (types, listener)
        self._listeners.append(entry)
        self.active = True
        self._opaque = (*self._opaque, *opaque)
        self._held.update(self._collect(scopes)[0])

        def unlisten() -> None:
            if entry in self._listeners:
                self._listeners.remove(entry)
            self.active = bool(self._listeners)

        return unlisten

    def _collect(self, scopes: Iterable[dict[str, Any]]) -> tuple[dict[int, Any], bool]:
        """The watched values held, by id; and whether the walk saw everything."""
        types = tuple(t for watched, _ in self._listeners for t in watched)
        opaque = self._opaque
        found: dict[int, Any] = {}
        seen: set[int] = set()
        # breadth first: the variables' own values are always looked at
        level: list[Any] = [value for scope in scopes for value in scope.values()]
        budget = BUDGET
        complete = True
        for depth in range(DEPTH + 1):
            below: list[Any] = []
            for value in level:
                if isinstance(value, _ATOMS):
                    continue
                if isinstance(value, types):
                    found[id(value)] = value
                    continue
                if depth == DEPTH or id(value) in seen or isinstance(value, opaque):
                    continue
                seen.add(id(value))
                inner = _inside(value)
                if inner is None:
                    continue
                if len(inner) > budget:  # too big to look into: skip it, look at the rest
                    complete = False
                    continue
                budget -= len(inner)
                below.extend(inner)
            if not below:
                break
            level = below
        return found, complete

    def check(self, scopes: Iterable[dict[str, Any]]) -> None:
        """Compare with what `scopes` hold now; tell the listeners about dropped values."""
        if not self._listeners:
            return
        now, complete = self._collect(scopes)
        if not complete:  # what the walk did not reach may still be held
            now = {**self._held, **now}
        dropped = [value for key, value in self._held.items() if key not in now]
        self._held = now
        for value in dropped:
            for types, listener in tuple(self._listeners):
                if isinstance(value, types):
                    listener(value)


def _inside(value: Any) -> list[Any] | None:
    """The values `value` holds (a container's items, a plain object's attributes)."""
    if isinstance(value, dict):
        return [*value.keys(), *value.values()]
    if isinstance(value, list | tuple | set | frozenset):
        return list(value)
    try:
        attributes = getattr(value, "__dict__", None)
    except Exception:  # noqa: BLE001 - a proxy whose attribute lookup fails holds nothing
        return None
    if type(attributes) is dict:
        return list(attributes.values())
    return None
