"""Re-parsing an edited program by re-reading only the items the edit touched.

A live edit usually changes a few characters of a large text. `reparse` finds the lines the
edit touched, the innermost container (the program, or a top-level machine) whose items
cover them, and parses just those items again; items before them are reused as they are,
items after them are reused with their line numbers moved. The result equals
``parse(new_text)`` in every field, positions included (a property test checks this); when
the edit changes the structure in a way this cannot follow, it falls back to a full parse.
"""

from __future__ import annotations

import dataclasses
import re
from bisect import bisect_right
from typing import Any

from .blocks import program_blocks, shift_code_lines
from .errors import LRPSyntaxError, Span
from .lexer import Lexer, normalize_newlines
from .parser import MachineItem, Parser, TopItem, build_machine, build_program
from .syntax import Block, Code, Event, Machine, Program, State, Var


class _Fallback(Exception):
    """The edit cannot be followed item by item: parse the whole text."""


def reparse(old: Program, text: str) -> Program:
    """Parse `text`, an edit of `old`'s source, reusing what the edit did not touch.

    Raises `LRPSyntaxError` exactly as `parse(text, old.filename)` would.
    """
    text = normalize_newlines(text)
    if text == old.source:
        return old
    reader = _Reparse(old, text)
    try:
        return reader.program()
    except (_Fallback, LRPSyntaxError):
        # A full parse, but blocks whose text and position are unchanged are not compiled
        # again: with 2,000 states that is most of a parse's time.
        return Parser(text, old.filename, reuse=reader.reusable).program()


def common_prefix(a: str, b: str) -> int:
    """Length of the common prefix of two texts, by halving (string slices compare in C)."""
    low, high = 0, min(len(a), len(b))
    if a[:high] == b[:high]:
        return high
    while low < high:
        middle = (low + high + 1) // 2
        if a[:middle] == b[:middle]:
            low = middle
        else:
            high = middle - 1
    return low


def common_suffix(a: str, b: str, limit: int) -> int:
    """Length of the common suffix of two texts, at most `limit` (so it cannot overlap a
    common prefix), by halving."""
    low, high = 0, max(limit, 0)
    if a[len(a) - high:] == b[len(b) - high:]:  # the usual case: one edit, no repeats around it
        return high
    while low < high:
        middle = (low + high + 1) // 2
        if a[len(a) - middle:] == b[len(b) - middle:]:
            low = middle
        else:
            high = middle - 1
    return low


class _Lines:
    """Offsets of line starts, to turn spans into offsets and back."""

    def __init__(self, text: str) -> None:
        self.starts = [0] + [match.end() for match in re.finditer("\n", text)]
        self.length = len(text)

    def offset(self, line: int, column: int) -> int:
        return self.starts[line - 1] + column - 1

    def line_of(self, offset: int) -> int:
        return bisect_right(self.starts, offset)

    def line_end(self, line: int) -> int:
        return self.starts[line] if line < len(self.starts) else self.length


def shift(node: Any, lines: int) -> Any:
    """A copy of a syntax node with every position and code line moved by `lines`."""
    kind = type(node)
    if lines == 0 or kind in _PLAIN:
        return node
    if kind is Span:  # _make builds the tuple in C; a named tuple's __new__ is Python
        return _make_span((node.line + lines, node.column, node.end_line + lines,
                           node.end_column, node.file))
    if kind is tuple:
        return tuple([shift(item, lines) for item in node])
    if kind is Code:
        return Code(
            shift_code_lines(node.body, lines) if node.body is not None else None,
            shift_code_lines(node.tail, lines) if node.tail is not None else None,
            node.column_offset, node.normalized, node.assigns, node.warnings,
        )
    names = _FIELDS.get(kind)
    if names is None:
        if not (dataclasses.is_dataclass(node) and not isinstance(node, type)):
            return node
        names = _FIELDS[kind] = tuple(f.name for f in dataclasses.fields(node))
    return kind(*[shift(getattr(node, name), lines) for name in names])


_FIELDS: dict[type, tuple[str, ...]] = {}
_make_span = Span._make
_PLAIN = {str, int, bool, type(None)}


def _in_order(items: list[Any]) -> list[Any]:
    return sorted(items, key=lambda item: (item.span.line, item.span.column))


def _machine_items(machine: Machine) -> list[Any]:
    return [*machine.states, *machine.variables, *machine.events, *machine.transitions]


def _repath(machine: Machine, name: str, path: str, name_span: Span | None) -> Machine:
    """The machine (and the machines nested in it) under a new name and path."""
    states = tuple(
        State(state.name, state.onentry, state.running, state.onexit,
              tuple(_repath(nested, nested.name, f"{path}/{state.name}/{nested.name}",
                            nested.name_span) for nested in state.machines),
              state.span, state.name_span) if state.machines else state
        for state in machine.states
    )
    return Machine(name, path, states, machine.variables, machine.events,
                   machine.transitions, machine.span, name_span)


# "(machine NAME" with the layout the lexer allows between them.
_MACHINE_HEADER = re.compile(r"\((?:\s+|;[^\n]*)*machine(?:\s+|;[^\n]*)+(?:[^\W]|-(?!>))+")
_UNIQUE_KINDS = (Var, Machine, State, Event)


class _Reparse:
    def __init__(self, old: Program, text: str) -> None:
        self.old = old
        self.text = text
        self.old_lines = _Lines(old.source)
        self.new_lines = _Lines(text)
        self.line_delta = len(self.new_lines.starts) - len(self.old_lines.starts)
        self.char_delta = len(text) - len(old.source)
        prefix = common_prefix(old.source, text)
        limit = min(len(old.source), len(text)) - prefix
        suffix = common_suffix(old.source, text, limit)
        self.prefix, self.suffix = prefix, suffix
        # The edit, widened to whole lines of the old text: [start, stop).
        first_line = self.old_lines.line_of(prefix)
        last_line = self.old_lines.line_of(max(len(old.source) - suffix, prefix))
        self.start = self.old_lines.starts[first_line - 1]
        self.stop = self.old_lines.line_end(last_line)
        self.first_line, self.last_line = first_line, last_line
        self._blocks: dict[tuple[str, Span], tuple[Block, int]] | None = None
        self.lexer = Lexer(text, old.filename, self.new_lines.starts)

    def extent(self, node: Any) -> tuple[int, int]:
        """Offsets of a node of the old program in the old text."""
        span = node.span
        return (self.old_lines.offset(span.line, span.column),
                self.old_lines.offset(span.end_line, span.end_column))

    def reusable(self, text: str, span: Span) -> Block | None:
        """The old program's block with this text at this span of the new text, if any:
        blocks before the edit are where they were, those after it moved by whole lines."""
        if self._blocks is None:
            self._blocks = {}
            for block in program_blocks(self.old):
                where = block.span
                if where.file is not None:
                    continue  # an imported module's block: not in this text
                if where.end_line < self.first_line:
                    self._blocks[(block.source, where)] = (block, 0)
                elif where.line > self.last_line:
                    moved = Span(where.line + self.line_delta, where.column,
                                 where.end_line + self.line_delta, where.end_column)
                    self._blocks[(block.source, moved)] = (block, self.line_delta)
        found = self._blocks.get((text, span))
        if found is None:
            return None
        block, lines = found
        return block if lines == 0 else shift(block, lines)

    def touched(self, items: list[Any]) -> range:
        """The indices of the items (in textual order) that overlap the edited lines, found
        by bisection: an item overlaps unless it ends before the first edited line or starts
        after the last one. Empty ranges start where the edit falls between items."""
        first = bisect_right(items, (self.first_line, 1),
                             key=lambda item: (item.span.end_line, item.span.end_column))
        last = bisect_right(items, self.last_line, key=lambda item: item.span.line)
        return range(first, max(first, last))

    def program(self) -> Program:
        old = self.old
        items: list[Any] = _in_order(
            [*old.variables, *old.machines, *old.spawns, *old.imports, *old.exports])
        touched = self.touched(items)
        if len(touched) == 1 and isinstance(items[touched[0]], Machine):
            position = touched[0]
            renamed = self.renamed_machine(items[position], items)
            if renamed is not None:
                return build_program([*items[:position], renamed, *items[position + 1:]],
                                     self.text, old.filename)
            start, stop = self.extent(items[position])
            if start < self.start and self.stop < stop:
                rebuilt = [*items[:position], self.machine(items[position]),
                           *(shift(item, self.line_delta) for item in items[position + 1:])]
                return build_program(rebuilt, self.text, old.filename)
        fresh = self.splice(items, lambda parser: parser.program_items(), 0, len(old.source))
        return build_program(fresh, self.text, old.filename)

    def renamed_machine(self, machine: Machine, items: list[Any]) -> Machine | None:
        """The machine under a new name, when the edit only retyped the name on its header
        line (nothing else on that line moves); None when it did more."""
        if self.line_delta != 0 or machine.name_span is None:
            return None
        name_span = machine.name_span
        if name_span.line == machine.span.end_line or any(
            item.span.line == name_span.line for item in _machine_items(machine)
        ):
            return None
        begin = self.old_lines.offset(name_span.line, name_span.column)
        end = self.old_lines.offset(name_span.end_line, name_span.end_column)
        if not (begin <= self.prefix and len(self.old.source) - self.suffix <= end):
            return None
        new_end = end + self.char_delta
        tokens = self.lexer.tokens(begin, new_end)
        if len(tokens) != 2 or tokens[0].kind != "name" or tokens[1].kind != "eof":
            return None
        name = tokens[0].text
        if any(isinstance(item, Machine) and item.name == name for item in items):
            return None  # a duplicate: the full parse names both
        return _repath(machine, name, name, tokens[0].span)

    def machine(self, machine: Machine) -> Machine:
        """The machine with its touched items re-read; the edit lies strictly inside it."""
        start, stop = self.extent(machine)
        header = _MACHINE_HEADER.match(self.text, start)
        if header is None or header.end() > self.start:
            raise _Fallback
        items: list[Any] = _in_order(
            [*machine.states, *machine.variables, *machine.events, *machine.transitions]
        )
        fresh = self.splice(
            items, lambda parser: parser.machine_items(machine.path, machine.name),
            header.end(), stop - 1,
        )
        span = machine.span
        moved = Span(span.line, span.column, span.end_line + self.line_delta, span.end_column)
        return build_machine(machine.name, machine.path, fresh, moved, machine.name_span)

    def splice(self, items: list[Any], read: Any, content_start: int, content_stop: int
               ) -> list[Any]:
        """The items before the edit as they are, the touched ones re-read, the ones after
        it moved. `content_start`/`content_stop` bound the container's items (old text)."""
        touched = self.touched(items)
        if touched:
            before, after = touched[0], touched[-1] + 1
        else:
            before = after = touched.start
        old_start = self.extent(items[before - 1])[1] if before > 0 else content_start
        old_stop = self.extent(items[after])[0] if after < len(items) else content_stop
        tokens = self.lexer.tokens(old_start, old_stop + self.char_delta)
        many = old_stop - old_start > 20_000  # re-reading a large region: reuse its blocks
        parser = Parser(self.text, self.old.filename, tokens,
                        reuse=self.reusable if many else None)
        fresh: list[TopItem | MachineItem] = read(parser)
        if parser.peek().kind != "eof":
            raise _Fallback
        result = [*items[:before], *fresh, *(shift(i, self.line_delta) for i in items[after:])]
        seen: set[tuple[str, str]] = set()
        for item in result:
            if isinstance(item, _UNIQUE_KINDS):
                key = (type(item).__name__, item.name)
                if key in seen:
                    raise _Fallback  # the full parse names both positions
                seen.add(key)
        return result
