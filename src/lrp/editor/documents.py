"""The language server's view of one open document: its text, the last program that parsed,
its symbol index and its diagnostics, recomputed on every change.

A change re-parses with `reparse` (only the items the edit touched) from the last program
that parsed, then runs the checker. The common keystroke, an edit inside one line of one
block, takes a shorter path: only that block is lexed and compiled again, and the checker's
findings are kept (the checker never reads block text), shifted along the edited line; the
program itself is brought up to date when navigation next needs it.
"""

from __future__ import annotations

import dataclasses
import re
from bisect import bisect_right
from dataclasses import dataclass, field

from ..language import Block, Diagnostic, LRPSyntaxError, Program, parse
from ..language.blocks import compile_block
from ..language.check import check
from ..language.errors import Codes, Span
from ..language.incremental import common_prefix, common_suffix, reparse
from ..language.lexer import Lexer
from ..language.modules import link
from .symbols import Index, index

_NEWLINE = re.compile("\n")


@dataclass(slots=True)
class Document:
    uri: str
    filename: str
    text: str = ""
    program: Program | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    checked: list[Diagnostic] = field(default_factory=list)  # check(linked), this file's
    linked: Program | None = None  # the program with its modules linked in
    _index: Index | None = None
    _blocks: list[tuple[int, int]] | None = None  # offsets of "[" and "]" in program.source

    def update(self, text: str) -> list[Diagnostic]:
        """Take the new text; its syntax error, or the checker's findings."""
        self.text = text
        quick = self._block_edit(text)
        if quick is not None:
            self.diagnostics = quick
            return quick
        return self._full(text)

    def _full(self, text: str) -> list[Diagnostic]:
        try:
            if self.program is not None:
                program = reparse(self.program, text)
            else:
                program = parse(text, self.filename)
        except LRPSyntaxError as error:
            self.diagnostics = [error.diagnostic]
            return self.diagnostics
        except RecursionError:
            self.diagnostics = [Diagnostic("error", "the program nests too deeply to be parsed",
                                           1, 1, self.filename, code=Codes.SYNTAX_ERROR)]
            return self.diagnostics
        if program is not self.program or self.linked is None:
            self.program = program
            self._index = None
            self._blocks = None
            try:
                self.linked = link(program)
            except LRPSyntaxError as error:  # a module missing, broken or in a cycle
                self.linked = program
                self.checked = [self._at_import(error)]
            else:
                self.checked = [d for d in check(self.linked) if d.filename == self.filename]
        self.diagnostics = self.checked
        return self.diagnostics

    def _at_import(self, error: LRPSyntaxError) -> Diagnostic:
        """A module's problem, shown where this document can show it: in place if it is in
        this file, else at the first import."""
        diagnostic = error.diagnostic
        if diagnostic.filename == self.filename or self.program is None:
            return diagnostic
        clause = self.program.imports[0]
        return dataclasses.replace(
            diagnostic, message=f"in module {diagnostic.headline()}",
            line=clause.path_span.line, column=clause.path_span.column,
            filename=self.filename, span=clause.path_span, source=None)

    @property
    def index(self) -> Index | None:
        """The symbol index of the last program that parsed (built when first asked for)."""
        if self.program is not None and self.program.source != self.text:
            self._full(self.text)  # catch up after quick block edits
        if self._index is None and self.linked is not None:
            self._index = index(self.linked)
        return self._index

    # -- the quick path --------------------------------------------------------------------

    def _block_edit(self, text: str) -> list[Diagnostic] | None:
        """Diagnostics for an edit inside one line of one block of the last program, or None
        when the edit is anything else."""
        program = self.program
        if program is None:
            return None
        old = program.source
        prefix = common_prefix(old, text)
        suffix = common_suffix(old, text, min(len(old), len(text)) - prefix)
        removed, added = old[prefix:len(old) - suffix], text[prefix:len(text) - suffix]
        if "\n" in removed or "\n" in added:
            return None
        blocks = self._block_offsets(program)
        at = bisect_right(blocks, (prefix, len(old))) - 1
        if at < 0:
            return None
        start, end = blocks[at]
        if not (start < prefix and len(old) - suffix <= end):
            return None
        delta = len(text) - len(old)
        try:
            tokens = [t for t in Lexer(text, program.filename).tokens(start, end + delta + 1)
                      if t.kind != "eof"]
        except LRPSyntaxError:
            return None  # the edit broke the block's extent: the full path says how
        if len(tokens) != 1 or tokens[0].kind != "block":
            return None
        token = tokens[0]
        if len(token.text) + 2 != end + delta + 1 - start:
            return None  # a "]" typed inside closed the block early (`[];rest]`: a comment)
        try:
            compile_block(token.text, token.span.line, token.first_column,
                          filename=program.filename, source=text)
        except LRPSyntaxError as error:
            return [error.diagnostic]
        line = old.count("\n", 0, prefix) + 1
        column = prefix - (old.rfind("\n", 0, prefix) + 1) + 1
        return [_shifted(d, line, column, delta) for d in self.checked]

    def _block_offsets(self, program: Program) -> list[tuple[int, int]]:
        if self._blocks is None:
            source = program.source
            starts = [0] + [match.end() for match in _NEWLINE.finditer(source)]

            def offset(line: int, column: int) -> int:
                return starts[line - 1] + column - 1

            self._blocks = sorted(
                (offset(b.span.line, b.span.column), offset(b.span.end_line, b.span.end_column) - 1)
                for b in _blocks(program)
            )
        return self._blocks


def _blocks(program: Program) -> list[Block]:
    found = [var.init for var in program.variables]
    for machine in program.all_machines():
        found += [var.init for var in machine.variables]
        found += [event.block for event in machine.events]
        found += [t.trigger for t in machine.transitions if type(t.trigger) is Block]
        for state in machine.states:
            if state.onentry:
                found += [item for item in state.onentry if isinstance(item, Block)]
            if state.running is not None:
                found.append(state.running)
            if state.onexit is not None:
                found.append(state.onexit)
    return [block for block in found if block.span.file is None]  # this file's own


def _shifted(diagnostic: Diagnostic, line: int, column: int, delta: int) -> Diagnostic:
    """The diagnostic after `delta` characters were inserted at `line`, `column`."""
    if delta == 0 or diagnostic.line != line or diagnostic.column <= column:
        return diagnostic
    span = diagnostic.region
    moved = Span(span.line, span.column + delta, span.end_line,
                 span.end_column + (delta if span.end_line == line else 0))
    return dataclasses.replace(diagnostic, column=diagnostic.column + delta, span=moved)
