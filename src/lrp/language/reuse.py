"""Items of an earlier parse that a parse of an edited text takes as they are.

An edit leaves the text before it and after it unchanged, and an item of the old program
(top-level, or of a machine at any depth) that lies wholly in that unchanged text reads the
same in the new text: the same tokens, so the same node, moved by the lines the edit added
when it comes after it. `ItemRuns` tells the lexer where such items start, so that it passes
over them and their unchanged siblings as one ``reused`` token, and gives the parser those
items, which it takes where items of their kind belong; anywhere else it reads their text as
usual. So the result, errors included, is what parsing the whole text gives (a property test
checks this), at the cost of the edited text and of one token per run.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from typing import Any

from .errors import Span
from .positions import shifted_all
from .syntax import Machine, Program, State


def _start(item: Any) -> tuple[int, int]:
    span = item.span
    return (span.line, span.column)


def _end(item: Any) -> tuple[int, int]:
    span = item.span
    return (span.end_line, span.end_column)


class Run:
    """Consecutive sibling items of the old program, unchanged by the edit."""

    __slots__ = ("end", "groups", "lines", "path")

    def __init__(self, groups: list[tuple[Any, ...]], lines: int, path: str | None,
                 end: int) -> None:
        self.groups = groups  # old nodes: of one kind each, in textual order
        self.lines = lines  # how far they moved
        self.path = path  # the path of the machine they belong to; None: top level
        self.end = end  # offset in the new text after the last of them

    def top_level(self) -> list[list[Any]] | None:
        """The items (by kind), moved, when they are top-level items; else None."""
        if self.path is not None:
            return None
        return self.moved()

    def in_machine(self, path: str) -> list[list[Any]] | None:
        """The items (by kind), moved, as items of the machine at `path`; None when they
        are not machine items, or hold nested machines whose paths would change."""
        if self.path is None or (self.path != path and _nests_machines(self.groups)):
            return None
        return self.moved()

    def moved(self) -> list[list[Any]]:
        return [shifted_all(group, self.lines) for group in self.groups]


def _nests_machines(groups: list[tuple[Any, ...]]) -> bool:
    """Does one of a machine's items (states hold machines) hold nested machines?"""
    return any(type(group[0]) is State and any(state.machines for state in group)
               for group in groups)


class ItemRuns:
    """The runs of old items in a new text: see the module docstring. `prefix` and `suffix`
    are the lengths of the text the edit left unchanged at the start and the end."""

    def __init__(self, old: Program, text: str, prefix: int, suffix: int,
                 old_starts: list[int], new_starts: list[int]) -> None:
        self.old = old
        self.text = text
        self.prefix = prefix
        self.old_end = len(old.source) - suffix
        self.delta = len(text) - len(old.source)
        self.line_delta = len(new_starts) - len(old_starts)
        self.old_starts = old_starts
        self.new_starts = new_starts
        self.found: dict[int, Run] = {}  # by offset in the new text
        top = (old.variables, old.machines, old.spawns, old.imports, old.exports)
        linked = bool(old.modules)  # a linked program's spans span several files
        self.top: Kinds = () if linked else top
        self.machines: tuple[Machine, ...] = () if linked else old.machines
        self.boundary = self.position(prefix)

    def position(self, offset: int) -> tuple[int, int]:
        """Line and column of an offset in the old text."""
        line = bisect_right(self.old_starts, offset)
        return line, offset - self.old_starts[line - 1] + 1

    def old_offset(self, position: tuple[int, int]) -> int:
        return self.old_starts[position[0] - 1] + position[1] - 1

    def run(self, span: Span) -> Run:
        """The run a ``reused`` token at `span` stands for."""
        return self.found[self.new_starts[span.line - 1] + span.column - 1]

    def at(self, offset: int, stop: int) -> int | None:
        """The end of the run of old items starting at `offset` of the new text, if any."""
        if offset < self.prefix:
            old_offset, after, lines = offset, False, 0
        elif offset >= self.old_end + self.delta:
            old_offset, after, lines = offset - self.delta, True, self.line_delta
            new_line = bisect_right(self.new_starts, offset)
            old_line = bisect_right(self.old_starts, old_offset)
            new_start, old_start = self.new_starts[new_line - 1], self.old_starts[old_line - 1]
            if self.text[new_start:offset] != self.old.source[old_start:old_offset]:
                return None  # the edit is earlier on its line: its column moved
        else:
            return None
        where = self.position(old_offset)
        found = self.siblings(where)
        if found is None:
            return None
        kinds, path = found
        groups: list[tuple[Any, ...]] = []
        last = where
        for group in kinds:
            first = bisect_left(group, where, key=_start)
            if after:  # after the edit: every later sibling is unchanged
                stop_index = len(group)
            else:  # before it: those that end before it starts
                stop_index = bisect_right(group, self.boundary, key=_end, lo=first)
            if stop_index > first:
                groups.append(group[first:stop_index])
                last = max(last, _end(group[stop_index - 1]))
        if last == where:
            return None  # the item starting here is one the edit touched
        end = self.old_offset(last) + (self.delta if after else 0)
        if end > stop:
            return None
        self.found[offset] = Run(groups, lines, path, end)
        return end

    def siblings(self, where: tuple[int, int]) -> tuple[Kinds, str | None] | None:
        """The item kinds of the container (the program, or a machine and its path) with an
        item starting at `where`; None when no old item starts there."""
        kinds, path, machines = self.top, None, self.machines
        while not _starts_one(kinds, where):
            machine = _containing(machines, where)
            if machine is None:
                return None
            kinds = (machine.states, machine.variables, machine.events, machine.transitions)
            path = machine.path
            state = _containing(machine.states, where)
            machines = state.machines if state is not None else ()
        return kinds, path


Kinds = tuple[tuple[Any, ...], ...]


def _starts_one(kinds: Kinds, where: tuple[int, int]) -> bool:
    """Does an item of these kinds (each in textual order) start at `where`?"""
    for group in kinds:
        index = bisect_left(group, where, key=_start)
        if index < len(group) and _start(group[index]) == where:
            return True
    return False


def _containing(items: tuple[Any, ...], where: tuple[int, int]) -> Any:
    """The item (of items in textual order) whose span strictly contains `where`."""
    index = bisect_right(items, where, key=_start) - 1
    if index >= 0:
        item = items[index]
        if _start(item) < where < _end(item):
            return item
    return None

