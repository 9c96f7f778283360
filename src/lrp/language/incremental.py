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

from .blocks import shift_code_lines
from .errors import LRPSyntaxError, Span
from .lexer import Lexer, normalize_newlines
from .parser import MachineItem, Parser, TopItem, build_machine, build_program, parse
from .syntax import Code, Event, Machine, Program, State, Var


class _Fallback(Exception):
    """The edit cannot be followed item by item: parse the whole text."""


def reparse(old: Program, text: str) -> Program:
    """Parse `text`, an edit of `old`'s source, reusing what the edit did not touch.

    Raises `LRPSyntaxError` exactly as `parse(text, old.filename)` would.
    """
    text = normalize_newlines(text)
    if text == old.source:
        return old
    try:
        return _Reparse(old, text).program()
    except (_Fallback, LRPSyntaxError):
        return parse(text, old.filename)


def _common_prefix(a: str, b: str) -> int:
    low, high = 0, min(len(a), len(b))
    while low < high:  # binary search on slice equality: C-speed comparisons
        middle = (low + high + 1) // 2
        if a[:middle] == b[:middle]:
            low = middle
        else:
            high = middle - 1
    return low


def _common_suffix(a: str, b: str, limit: int) -> int:
    low, high = 0, limit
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
    if kind is Span:
        return Span(node.line + lines, node.column, node.end_line + lines, node.end_column,
                    node.file)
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
_PLAIN = {str, int, bool, type(None)}


def _in_order(items: list[Any]) -> list[Any]:
    return sorted(items, key=lambda item: (item.span.line, item.span.column))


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
        prefix = _common_prefix(old.source, text)
        limit = min(len(old.source), len(text)) - prefix
        suffix = _common_suffix(old.source, text, limit)
        # The edit, widened to whole lines of the old text: [start, stop).
        first_line = self.old_lines.line_of(prefix)
        last_line = self.old_lines.line_of(max(len(old.source) - suffix, prefix))
        self.start = self.old_lines.starts[first_line - 1]
        self.stop = self.old_lines.line_end(last_line)
        self.first_line, self.last_line = first_line, last_line
        self.lexer = Lexer(text, old.filename, self.new_lines.starts)

    def extent(self, node: Any) -> tuple[int, int]:
        """Offsets of a node of the old program in the old text."""
        span = node.span
        return (self.old_lines.offset(span.line, span.column),
                self.old_lines.offset(span.end_line, span.end_column))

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
            start, stop = self.extent(items[position])
            if start < self.start and self.stop < stop:
                rebuilt = [*items[:position], self.machine(items[position]),
                           *(shift(item, self.line_delta) for item in items[position + 1:])]
                return build_program(rebuilt, self.text, old.filename)
        fresh = self.splice(items, lambda parser: parser.program_items(), 0, len(old.source))
        return build_program(fresh, self.text, old.filename)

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
        parser = Parser(self.text, self.old.filename, tokens)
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
