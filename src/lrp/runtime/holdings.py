"""Noticing values dropped from variables: handles (publishers, subscriptions) to close.

A live update re-initialises or removes variables, a restart re-initialises all of them and a
stopped instance takes its variables with it. `Holdings` compares, after each step, update
and restart, which values of the watched types the variables still hold, and tells its
listeners about those no variable holds any more (each once). Only top-level variable values
count: a handle kept inside a list is not seen.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

Listener = Callable[[Any], None]


class Holdings:
    """The watched values the variables hold, by identity; costs nothing with no listener."""

    def __init__(self) -> None:
        self._listeners: list[tuple[tuple[type, ...], Listener]] = []
        self._held: dict[int, Any] = {}

    @property
    def active(self) -> bool:
        return bool(self._listeners)

    def listen(self, types: tuple[type, ...], listener: Listener,
               scopes: Iterable[dict[str, Any]]) -> Callable[[], None]:
        """Call `listener(value)` when a value of one of `types` leaves every variable."""
        entry = (types, listener)
        self._listeners.append(entry)
        self._held.update(self._collect(scopes))

        def unlisten() -> None:
            if entry in self._listeners:
                self._listeners.remove(entry)

        return unlisten

    def _collect(self, scopes: Iterable[dict[str, Any]]) -> dict[int, Any]:
        types = tuple(t for watched, _ in self._listeners for t in watched)
        return {id(value): value for scope in scopes for value in scope.values()
                if isinstance(value, types)}

    def check(self, scopes: Iterable[dict[str, Any]]) -> None:
        """Compare with what `scopes` hold now; tell the listeners about dropped values."""
        if not self._listeners:
            return
        now = self._collect(scopes)
        dropped = [value for key, value in self._held.items() if key not in now]
        self._held = now
        for value in dropped:
            for types, listener in tuple(self._listeners):
                if isinstance(value, types):
                    listener(value)
