"""Re-parsing an edited program by re-reading only the items the edit touched.

A live edit usually changes a few characters of a large text. `reparse` finds the lines the
edit touched, the innermost container (the program, or a top-level machine) whose items
cover them, and parses just those items again; items before them are reused as they are,
items after them are reused moved to their new lines (lazily: `positions`). Edits far apart
(a machine's name and the spawn naming it) are followed one line at a time. The result
equals ``parse(new_text)`` in every field, positions included (a property test checks
this); when the edit changes the structure in a way this cannot follow, it falls back to a
full parse that still reuses every compiled block whose text and position it knows.
"""

from __future__ import annotations

import re
import threading
from bisect import bisect_right
from collections import OrderedDict
from collections.abc import Callable, Sequence
from typing import Any

from .blocks import program_blocks
from .errors import LRPSyntaxError, Span
from .lexer import Lexer, Token, normalize_newlines
from .parser import Parser, ReusingParser
from .positions import shifted, shifted_all
from .reuse import ItemRuns
from .syntax import Block, Event, Export, Import, Machine, Program, Spawn, State, Transition, Var


class _Fallback(Exception):
    """The edit cannot be followed item by item: parse the whole text."""


HUNKS = 4  # separate edits followed one by one before the whole edited stretch is re-read


def reparse(old: Program, text: str) -> Program:
    """Parse `text`, an edit of `old`'s source, reusing what the edit did not touch.

    Raises `LRPSyntaxError` exactly as `parse(text, old.filename)` would.
    """
    text = normalize_newlines(text)
    if text == old.source:
        return old
    try:
        return _follow(old, text, HUNKS)
    except (_Fallback, LRPSyntaxError):
        return reread(old, text)


def reread(old: Program, text: str) -> Program:
    """`parse(text)`, edited from `old`'s source, reading only the text the edit changed:
    the old items before and after it are taken as they are (`reuse`), and its blocks whose
    text and position are unchanged are not compiled again."""
    text = normalize_newlines(text)
    reader = _Reparse(old, text)
    runs = ItemRuns(old, text, reader.prefix, reader.suffix, reader.old_lines.starts,
                    reader.new_lines.starts)
    program = ReusingParser(text, old.filename, reuse=reader.reusable, runs=runs).program()
    _remember_lines(program, reader.new_lines.starts)
    return program


def _follow(old: Program, text: str, hunks: int) -> Program:
    """The edit followed item by item; when it spans several lines and `hunks` allows,
    its first edited line first, then the rest (each step a valid program, or this fails)."""
    reader = _Reparse(old, text)
    if hunks > 1 and reader.last_line - reader.first_line >= 2:
        first = reader.first_line_only()
        if first is not None:
            try:
                return _follow(_follow(old, first, 1), text, hunks - 1)
            except (_Fallback, LRPSyntaxError):
                pass  # the first line alone does not parse: read the whole stretch
    return reader.program()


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


_NEWLINE = re.compile("\n")


class _Lines:
    """Offsets of line starts, to turn spans into offsets and back."""

    def __init__(self, starts: list[int], length: int) -> None:
        self.starts = starts
        self.length = length

    def offset(self, line: int, column: int) -> int:
        return self.starts[line - 1] + column - 1

    def line_of(self, offset: int) -> int:
        return bisect_right(self.starts, offset)

    def line_end(self, line: int) -> int:
        return self.starts[line] if line < len(self.starts) else self.length


# The line starts of the last texts re-read, so the next edit need not scan them: keyed by
# the text object (kept, so its id is not reused), not by the program, which would keep
# four versions of a large program alive and free one inside a later update.
_KNOWN_LINES: OrderedDict[int, tuple[str, list[int]]] = OrderedDict()
_KNOWN_LOCK = threading.Lock()


def _line_starts(program: Program) -> list[int]:
    source = program.source
    with _KNOWN_LOCK:
        known = _KNOWN_LINES.get(id(source))
    if known is not None and known[0] is source:
        return known[1]
    starts = [0] + [match.end() for match in _NEWLINE.finditer(source)]
    _remember_lines(program, starts)  # a failed re-read's fallback reads them again
    return starts


def _remember_lines(program: Program, starts: list[int]) -> None:
    source = program.source
    with _KNOWN_LOCK:
        _KNOWN_LINES[id(source)] = (source, starts)
        while len(_KNOWN_LINES) > 4:
            _KNOWN_LINES.popitem(last=False)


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


# "(machine NAME" with the layout the lexer allows between them. The layout is matched
# possessively, one character or comment at a time: `(?:\s+|;[^\n]*)*` backtracked through
# every way of splitting a run of blanks or semicolons, exponential in its length (a fuzz
# case of many blanks after "(" hung the re-parse).
_MACHINE_HEADER = re.compile(r"\((?:\s|;[^\n]*+)*+machine(?:\s|;[^\n]*+)++(?:[^\W]|-(?!>))+")
# The kinds of items of the program and of a machine, in the order of their fields.
_TOP_KINDS: tuple[type, ...] = (Var, Machine, Spawn, Import, Export)
_MACHINE_KINDS: tuple[type, ...] = (State, Var, Event, Transition)
_UNIQUE_KINDS = (Var, Machine, State, Event)  # one name per scope


def _end(item: Any) -> tuple[int, int]:
    span = item.span
    return (span.end_line, span.end_column)


def _start_line(item: Any) -> int:
    return item.span.line  # type: ignore[no-any-return]


class _Reparse:
    def __init__(self, old: Program, text: str) -> None:
        self.old = old
        self.text = text
        old_starts = _line_starts(old)
        self.old_lines = _Lines(old_starts, len(old.source))
        self.char_delta = len(text) - len(old.source)
        prefix = common_prefix(old.source, text)
        limit = min(len(old.source), len(text)) - prefix
        suffix = common_suffix(old.source, text, limit)
        self.prefix, self.suffix = prefix, suffix
        old_end = len(old.source) - suffix
        # Line starts of the new text: those up to the edit kept, those after it moved.
        new_starts = old_starts[:bisect_right(old_starts, prefix)]
        new_starts += [match.end() for match in _NEWLINE.finditer(text, prefix, old_end
                                                                    + self.char_delta)]
        delta = self.char_delta
        new_starts += [start + delta for start in old_starts[bisect_right(old_starts, old_end):]]
        self.new_lines = _Lines(new_starts, len(text))
        self.line_delta = len(new_starts) - len(old_starts)
        # The edit, widened to whole lines of the old text: [start, stop).
        first_line = self.old_lines.line_of(prefix)
        last_line = self.old_lines.line_of(max(old_end, prefix))
        self.start = self.old_lines.starts[first_line - 1]
        self.stop = self.old_lines.line_end(last_line)
        self.first_line, self.last_line = first_line, last_line
        self._blocks: dict[tuple[str, Span], tuple[Block, int]] | None = None
        self.lexer = Lexer(text, old.filename, new_starts)

    def first_line_only(self) -> str | None:
        """The old text with only the edit's first line changed as in the new text (the
        rest as it was), when the rest of the edit lies on later lines; else None."""
        old, new = self.old.source, self.text
        old_end, new_end = old.find("\n", self.prefix), new.find("\n", self.prefix)
        if old_end < 0 or new_end < 0 or old_end >= len(old) - self.suffix:
            return None
        middle = new[:new_end] + old[old_end:]
        return middle if middle not in (old, new) else None

    def offset_of(self, node: Any, end: bool = False) -> int:
        """The offset in the old text where a node of the old program starts (or ends)."""
        span = node.span
        if end:
            return self.old_lines.offset(span.end_line, span.end_column)
        return self.old_lines.offset(span.line, span.column)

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
        return block if lines == 0 else shifted(block, lines)

    def touched(self, items: Sequence[Any]) -> tuple[int, int]:
        """The indices [first, last) of the items (one kind, in textual order) that overlap
        the edited lines, by bisection: an item overlaps unless it ends before the first
        edited line or starts after the last one."""
        first = bisect_right(items, (self.first_line, 1), key=_end)
        last = bisect_right(items, self.last_line, key=_start_line)
        return first, max(first, last)

    # -- the program ------------------------------------------------------------------

    def program(self) -> Program:
        old = self.old
        groups = (old.variables, old.machines, old.spawns, old.imports, old.exports)
        cuts = [self.touched(items) for items in groups]
        first, last = cuts[1]
        if last - first == 1 and all(a == b for a, b in cuts[:1] + cuts[2:]):
            machine = old.machines[first]  # the only item the edit touched
            edited = self.header(machine) or self.machine(machine)
            if edited is not None:
                machines = (*old.machines[:first], edited, *old.machines[last:])
                return self.build_program(old.variables, machines, old.spawns, old.imports,
                                          old.exports, cuts)
        variables, machines, spawns, imports, exports = self.splice(
            groups, cuts, _TOP_KINDS, lambda parser: parser.program_items(), 0, len(old.source))
        return self.build_program(variables, machines, spawns, imports, exports, None)

    def build_program(self, variables: tuple[Any, ...], machines: tuple[Any, ...],
                      spawns: tuple[Any, ...], imports: tuple[Any, ...],
                      exports: tuple[Any, ...], cuts: list[tuple[int, int]] | None
                      ) -> Program:
        """The new program; with `cuts`, the groups are the old ones (one machine replaced)
        whose items after the edit still have to be moved."""
        if cuts is not None:
            variables, machines, spawns, imports, exports = (
                _moved_after(items, cut[1], self.line_delta)
                for items, cut in zip((variables, machines, spawns, imports, exports), cuts,
                                      strict=True)
            )
        program = Program(variables, machines, spawns, self.text, self.old.filename,
                          imports, exports)
        _remember_lines(program, self.new_lines.starts)
        return program

    def header(self, machine: Machine) -> Machine | None:
        """The machine after an edit inside its header ``(machine NAME`` (its name retyped,
        a line break or comment added in it): its items as they were, moved by the lines
        the edit added, renamed if the name changed; None when the edit did more."""
        name_span = machine.name_span
        if name_span is None or name_span.line == machine.span.end_line:
            return None
        kinds = (machine.states, machine.variables, machine.events, machine.transitions)
        if any(items and items[0].span.line == name_span.line for items in kinds):
            return None  # an item starts on the header line: its column may move
        start = self.offset_of(machine)
        name_end = self.old_lines.offset(name_span.end_line, name_span.end_column)
        if not (start < self.prefix and len(self.old.source) - self.suffix <= name_end):
            return None
        new_end = name_end + self.char_delta
        tokens = self.lexer.tokens(start, new_end)
        if ([token.kind for token in tokens] != ["(", "name", "name", "eof"]
                or tokens[1].text != "machine" or tokens[2].span.end_line != tokens[3].span.line
                or tokens[2].span.end_column != tokens[3].span.column):
            return None  # the name must still end where the unchanged text resumes
        name = tokens[2]
        if name.text != machine.name and any(m.name == name.text for m in self.old.machines):
            return None  # a duplicate: the full parse names both
        lines, span = self.line_delta, machine.span
        states, variables, events, transitions = (_moved_after(items, 0, lines)
                                                  for items in kinds)
        moved = Machine(machine.name, machine.path, states, variables, events, transitions,
                        Span(span.line, span.column, span.end_line + lines, span.end_column),
                        name.span)
        if name.text == machine.name:
            return moved
        return _repath(moved, name.text, name.text, name.span)

    def machine(self, machine: Machine) -> Machine | None:
        """The machine with its touched items re-read, when the edit lies inside it: after
        its name (on the header line, say) and before its closing ``)``."""
        start, stop = self.offset_of(machine), self.offset_of(machine, end=True)
        if machine.name_span is None or len(self.old.source) - self.suffix > stop - 1:
            return None
        header = _MACHINE_HEADER.match(self.text, start)
        name_end = self.old_lines.offset(machine.name_span.end_line,
                                         machine.name_span.end_column)
        if header is None or header.end() != name_end or name_end > self.prefix:
            return None  # the name itself changed
        groups = (machine.states, machine.variables, machine.events, machine.transitions)
        cuts = [self.touched(items) for items in groups]
        closing = stop - 1 + self.char_delta  # where its ")" now is: the edit may share its line
        states, variables, events, transitions = self.splice(
            groups, cuts, _MACHINE_KINDS,
            lambda parser: parser.machine_items(machine.path, machine.name), name_end, stop - 1,
            closing if self.stop >= stop else None)
        end_line = self.new_lines.line_of(closing)
        end_column = closing - self.new_lines.starts[end_line - 1] + 2
        span = machine.span
        moved = Span(span.line, span.column, end_line, end_column)
        return Machine(machine.name, machine.path, states, variables, events, transitions,
                       moved, machine.name_span)

    def tokens_to(self, start: int, closing: int) -> list[Token]:
        """The tokens of the new text from `start` up to the ``)`` at offset `closing`, read
        to the end of its line so that nothing before it (a comment) swallows it."""
        line = self.new_lines.line_of(closing)
        tokens = self.lexer.tokens(start, self.new_lines.line_end(line))
        column = closing - self.new_lines.starts[line - 1] + 1
        for index, token in enumerate(tokens):
            if token.kind == ")" and token.span.line == line and token.span.column == column:
                return [*tokens[:index], Token("eof", "", Span(line, column, line, column))]
        raise _Fallback

    def splice(self, groups: Sequence[tuple[Any, ...]], cuts: list[tuple[int, int]],
               kinds: tuple[type, ...], read: Callable[[Parser], list[Any]],
               content_start: int, content_stop: int, closing: int | None = None
               ) -> list[tuple[Any, ...]]:
        """Each group (the items of one kind, in textual order) with its touched items
        re-read: the items before the edit as they are, those after it moved.
        `content_start`/`content_stop` bound the container's items (old text). `closing`
        is the offset in the new text of the container's ``)`` when the edit shares its
        line: it must still be a ``)`` token there (a ``;`` typed before it comments it)."""
        old_start, old_stop = content_start, content_stop
        for items, (first, last) in zip(groups, cuts, strict=True):
            if first > 0:
                old_start = max(old_start, self.offset_of(items[first - 1], end=True))
            if last < len(items):
                old_stop = min(old_stop, self.offset_of(items[last]))
        if closing is not None and old_stop == content_stop:
            tokens = self.tokens_to(old_start, closing)
        else:
            tokens = self.lexer.tokens(old_start, old_stop + self.char_delta)
        many = old_stop - old_start > 20_000  # re-reading a large region: reuse its blocks
        parser = Parser(self.text, self.old.filename, tokens,
                        reuse=self.reusable if many else None)
        fresh = read(parser)
        if parser.peek().kind != "eof":
            raise _Fallback
        result = []
        for items, (first, last), kind in zip(groups, cuts, kinds, strict=True):
            new: list[Any] = [item for item in fresh if type(item) is kind]
            if new and kind in _UNIQUE_KINDS:
                names = {item.name for item in new}
                if any(item.name in names for item in (*items[:first], *items[last:])):
                    raise _Fallback  # a duplicate: the full parse names both positions
            if not new and first == last:
                result.append(_moved_after(items, last, self.line_delta))
            else:
                result.append((*items[:first], *new,
                               *shifted_all(items[last:], self.line_delta)))
        return result


def _moved_after(items: tuple[Any, ...], index: int, lines: int) -> tuple[Any, ...]:
    """The items, those from `index` on moved by `lines`."""
    if lines == 0 or index >= len(items):
        return items
    return (*items[:index], *shifted_all(items[index:], lines))
