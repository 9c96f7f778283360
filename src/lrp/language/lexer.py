"""Turning LRP text into tokens: parentheses, names, integers, arrows and Python blocks.

A block runs from ``[`` to its matching ``]``; brackets inside Python string literals and
``#`` comments do not count. Every token carries its `Span`.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from typing import Literal, NamedTuple, Protocol

from .errors import LRPSyntaxError, Span

TokenKind = Literal[
    "(", ")", "name", "int", "->", "*->", ":=", "block", "string", "eof", "reused"
]

OPENERS = "([{"
CLOSERS = ")]}"


class Runs(Protocol):
    """Where items of an earlier parse can be taken as they are (see `lrp.language.reuse`)."""

    def at(self, offset: int, stop: int) -> int | None:
        """The offset after the run of old items starting at `offset` in the text (a ``(``
        the lexer just met), when there is one ending by `stop`; else None."""


class Token(NamedTuple):
    """A token; a ``reused`` one stands for a run of items an earlier parse read (its span
    covers them; `Runs` knows them by where it starts)."""

    kind: TokenKind
    text: str
    span: Span
    first_column: int = 0  # blocks: 0-based column of the character after "["


def normalize_newlines(text: str) -> str:
    """Accept ``\\n``, ``\\r\\n`` and lone ``\\r`` (old LRP files) alike."""
    if "\r" not in text:  # the usual case: a search, where replacing copies the text twice
        return text
    return text.replace("\r\n", "\n").replace("\r", "\n")


_TOKEN = re.compile(
    r"""(?P<comment>;[^\n]*)
      | (?P<open>\()
      | (?P<close>\))
      | (?P<sblock>\[(?:[^][()'"#{}\n]|\([^][()'"#{}\n]*\))*\])
      | (?P<block>\[)
      | (?P<stararrow>\*->)
      | (?P<arrow>->)
      | (?P<assign>:=)
      | (?P<name>(?:[^\W]|-(?!>))+)
      | (?P<string>'[^'\n]*'|"[^"\n]*")
      | (?P<bad>\S)
    """,
    re.VERBOSE,
)
# `sblock` is the common block that needs no scanning: on one line, no strings, comments or
# brackets, parentheses at most one deep. Any other "[" goes through `Lexer.block`.
_KINDS: dict[str, TokenKind] = {  # the tokens of one line and no content to scan
    "open": "(", "close": ")", "stararrow": "*->", "arrow": "->", "assign": ":=", "name": "name",
    "string": "string",
}
_new = tuple.__new__  # builds a Token or Span in C: a named tuple's __new__ is Python code
_BLOCK_STOP = re.compile(r"[\[\](){}'\"#]")


class Lexer:
    """Scans normalised text into a list of tokens (see `tokenize`)."""

    def __init__(self, text: str, filename: str, line_starts: list[int] | None = None,
                 runs: Runs | None = None) -> None:
        self.text = text
        self.filename = filename
        self._line_starts = line_starts  # offsets where lines start; computed when needed
        self._stop = len(text)
        self.runs = runs  # items of an earlier parse that need no reading again

    def position(self, offset: int) -> tuple[int, int]:
        """1-based line and column of a character offset."""
        if self._line_starts is None:
            self._line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        line = bisect_right(self._line_starts, offset)
        return line, offset - self._line_starts[line - 1] + 1

    def error(self, message: str, offset: int, hint: str | None = None) -> LRPSyntaxError:
        line, column = self.position(offset)
        return LRPSyntaxError(
            message, line, column, filename=self.filename, source=self.text, hint=hint
        )

    def tokens(self, start: int = 0, stop: int | None = None) -> list[Token]:
        """Tokens of ``text[start:stop]``, with positions in the whole text."""
        found: list[Token] = []
        append = found.append
        text = self.text
        stop = len(text) if stop is None else stop
        self._stop = stop
        pos = start
        line, column = self.position(start) if start else (1, 1)
        line_start, last = start - column + 1, start
        runs = self.runs
        simple = _KINDS.get
        count = text.count
        scanning = True
        while scanning:
            scanning = False
            for match in _TOKEN.finditer(text, pos, stop):
                start, end = match.span()
                if start != last:  # layout before the token: count the lines it ends
                    newlines = count("\n", last, start)
                    if newlines:
                        line += newlines
                        line_start = text.rfind("\n", last, start) + 1
                last = end
                column = start - line_start + 1
                group = match.lastgroup
                kind = simple(group)  # type: ignore[arg-type]
                if kind is not None:  # a token of one line and no content to scan
                    word = text[start:end]
                    if kind == "name" and word.isdigit():
                        if not word.isascii():  # e.g. '1₅5': Python's int() refuses it
                            raise self.error(f"number {word!r} has digits other than 0-9; "
                                             "write it with 0-9", start)
                        kind = "int"
                    elif kind == "(" and runs is not None and (
                            (after := runs.at(start, stop)) is not None):
                        # Old items, unchanged: one token, and lexing goes on after them.
                        newlines = count("\n", start, after)
                        end_line = line + newlines
                        if newlines:
                            line_start = text.rfind("\n", start, after) + 1
                        span = _new(Span, (line, column, end_line, after - line_start + 1, None))
                        append(_new(Token, ("reused", "", span, 0)))
                        line, pos, last = end_line, after, after
                        scanning = True
                        break
                    span = _new(Span, (line, column, line, column + end - start, None))
                    append(_new(Token, (kind, word, span, 0)))
                elif group == "comment":
                    continue
                elif group == "sblock":
                    first = len(text[line_start:start + 1].expandtabs(8))
                    span = _new(Span, (line, column, line, column + end - start, None))
                    append(_new(Token, ("block", text[start + 1:end - 1], span, first)))
                elif group == "block":
                    token, pos = self.block(start, line, column, line_start)
                    append(token)
                    last = pos
                    line, line_start = token.span.end_line, pos - token.span.end_column + 1
                    scanning = True
                    break
                else:  # "bad"
                    char = match.group()
                    if char == "]":
                        raise self.error("unexpected ']' outside a block", start)
                    raise self.error(f"unexpected character {char!r}", start)
        newlines = count("\n", last, stop)
        if newlines:
            line += newlines
            line_start = text.rfind("\n", last, stop) + 1
        column = stop - line_start + 1
        append(_new(Token, ("eof", "", _new(Span, (line, column, line, column, None)), 0)))
        return found

    def block(self, start: int, line: int, column: int, line_start: int) -> tuple[Token, int]:
        """Scan ``[ ... ]`` with Python-aware bracket matching; returns the token and the
        offset after its ``]``."""
        text = self.text
        pos = start + 1
        first_column = len(text[line_start:pos].expandtabs(8))
        stack: list[str] = []
        comment_bracket: int | None = None
        while True:
            match = _BLOCK_STOP.search(text, pos, self._stop)
            if match is None:
                break
            char = match.group()
            pos = match.start()
            if char in "'\"":
                pos = self.string_literal(pos)
                continue
            if char == "#":
                end = text.find("\n", pos, self._stop)
                end = self._stop if end < 0 else end
                bracket = text.find("]", pos, end)
                if bracket >= 0 and not stack and comment_bracket is None:
                    comment_bracket = bracket
                pos = end
                continue
            if char in OPENERS:
                stack.append(char)
            elif OPENERS[CLOSERS.index(char)] in stack:
                # Close the innermost matching opener; unclosed ones inside it are Python's
                # to report ("'(' was never closed"), at their real position.
                opener = OPENERS[CLOSERS.index(char)]
                while stack.pop() != opener:
                    pass
            elif char == "]":
                end_line = line + text.count("\n", start, pos)
                end_column = pos + 2 - (text.rfind("\n", 0, pos) + 1)
                span = Span(line, column, end_line, end_column)
                return Token("block", text[start + 1:pos], span, first_column), pos + 1
            pos += 1
        hint = None
        if comment_bracket is not None:
            line, column = self.position(comment_bracket)
            hint = (
                f"note: the ']' at {line}:{column} is inside a '#' comment, which runs to "
                "the end of its line, so it does not close the block"
            )
        raise self.error("unterminated block: this '[' has no matching ']'", start, hint)

    def string_literal(self, start: int) -> int:
        """Skip a Python string literal starting at its quote; returns the offset after it."""
        text = self.text
        quote = text[start]
        delimiter = quote * 3 if text.startswith(quote * 3, start) else quote
        pos = start + len(delimiter)
        while pos < self._stop:
            char = text[pos]
            if char == "\\":
                pos += 2
            elif text.startswith(delimiter, pos, self._stop):
                return pos + len(delimiter)
            elif char == "\n" and len(delimiter) == 1:
                break
            else:
                pos += 1
        raise self.error("unterminated string literal in block", start)


def tokenize(text: str, filename: str = "<program>") -> list[Token]:
    """Tokens of already-normalised text, ending with an ``eof`` token."""
    return Lexer(text, filename).tokens()
