"""The namespace a block runs in: fresh per execution (`LiveNamespace`), or kept per instance
for the simple blocks that make up most of a step (`InstanceNamespace`).

Either way the rule is the one `evaluator.py` states: declared variables are read from, and
assigned to, the scopes that hold them at the moment of use; host bindings and builtins come
next; every other name a block binds is local to that execution. A fresh namespace per
execution gets this by construction, at the price of a copy per block. A block that defines
no function, lambda, class or comprehension, and reaches neither ``globals()`` nor ``exec``
(`is_simple`), leaves nothing behind that could hold on to its namespace, so its instance
can keep one: the host bindings and builtins are stored in it once, the variables are never
stored in it (a read misses and `__missing__` fetches the current value from the scopes),
and what a block bound for itself is undone after it ran (`InstanceNamespace.forget`).
"""

from __future__ import annotations

import builtins
from collections.abc import Iterable
from types import CodeType
from typing import Any

from ..language.syntax import Code

Scope = dict[str, Any]
_MISSING = object()


class _ScopedNamespace(dict[str, Any]):
    """What both namespaces share: assigning a name a scope holds writes to that scope (the
    innermost first), at once; any other name is bound in the namespace itself."""

    __slots__ = ("scopes",)
    scopes: tuple[Scope, ...]

    def __setitem__(self, name: str, value: Any) -> None:
        for scope in self.scopes:
            if name in scope:
                scope[name] = value
                return
        dict.__setitem__(self, name, value)


class LiveNamespace(_ScopedNamespace):
    """The globals dict a block runs in: host bindings and the block's own names are stored
    in it; declared variables are not copied in but read from, and assigned to, the scopes
    that hold them (innermost first) at the moment of use. So a function the block defines
    (a lambda kept in a variable, say) reads the variables' current values when it is called
    later, not those of the execution that defined it."""

    __slots__ = ()

    def __init__(self, base: Scope, scopes: tuple[Scope, ...]) -> None:
        super().__init__(base)
        self.scopes = scopes

    def __getitem__(self, name: str) -> Any:
        for scope in self.scopes:
            if name in scope:
                return scope[name]
        return dict.__getitem__(self, name)

    def forget(self, names: Iterable[str]) -> None:
        """Nothing to undo: a fresh namespace is dropped after its one execution (and the
        interpreter writes back what it bound, see `Evaluator.run`)."""


class InstanceNamespace(_ScopedNamespace):
    """One instance's namespace for its simple blocks, valid for one layout of the scopes
    (`epoch`: the interpreter makes a new one when a live update or restart may have added
    or removed variables).

    It holds `initial` (builtins, then the host bindings) less the names a visible variable
    shadows. Reading a name it lacks (`__missing__`, called by the dict lookup Python makes
    for a name) looks in the scopes, innermost first, at that moment; assigning a name a
    scope holds writes to that scope, at once."""

    __slots__ = ("initial", "hidden", "epoch")

    def __init__(self, initial: Scope, scopes: tuple[Scope, ...], epoch: int) -> None:
        super().__init__(initial)
        hidden = set()
        for scope in scopes:
            for name in scope:
                if name in initial:
                    hidden.add(name)
                    self.pop(name, None)
        self.scopes = scopes
        self.initial = initial
        self.hidden = frozenset(hidden)  # host bindings and builtins a variable shadows
        self.epoch = epoch

    def __missing__(self, name: str) -> Any:
        for scope in self.scopes:
            value = scope.get(name, _MISSING)
            if value is not _MISSING:
                return value
        value = self.initial.get(name, _MISSING)  # shadowed by a variable that has gone
        if value is _MISSING:
            raise KeyError(name)
        return value

    def forget(self, names: Iterable[str]) -> None:
        """Undo what one execution bound (or deleted) for itself: each of `names` goes back
        to its host binding or builtin, or away. A variable's name was never stored here,
        and one that shadows a host binding must stay absent."""
        initial = self.initial
        hidden = self.hidden
        for name in names:
            if name in hidden:
                continue
            value = initial.get(name, _MISSING)
            if value is _MISSING:
                dict.pop(self, name, None)
            else:
                dict.__setitem__(self, name, value)


def initial_names(base: Scope) -> Scope:
    """What an `InstanceNamespace` starts from: the builtins, overlaid by `base` (which holds
    ``__builtins__``, ``lrp`` and the host bindings), so neither needs a second lookup."""
    return {**vars(builtins), **base}


def _has_nested_code(code: CodeType | None) -> bool:
    return code is not None and any(isinstance(const, CodeType) for const in code.co_consts)


def is_reader(code: Code) -> bool:
    """Can a block run in its machine's exact-dict namespace (`Evaluator.reader_namespace`,
    where the compiled step copies its variables in)? Only a
    simple block that binds no name at all (an event, `[motors.forward(step)]`)."""
    return code.assigns is not None and not code.assigns and is_simple(code)


def read_names(code: Code) -> frozenset[str]:
    """Every name `code` may read (a superset: attribute names are among them)."""
    names: set[str] = set()
    for part in (code.body, code.tail):
        if part is not None:
            names.update(part.co_names)
    return frozenset(names)


def is_simple(code: Code) -> bool:
    """Can a block run in its instance's kept namespace? Only if nothing it runs can keep
    a reference to the namespace (no nested code: functions, lambdas, classes and
    comprehensions keep their globals) and every name it binds is known (`assigns`)."""
    return (code.assigns is not None and not _has_nested_code(code.body)
            and not _has_nested_code(code.tail))
