"""Turning LRP text into tokens: parentheses, names, integers, arrows and Python blocks.

A block runs from ``[`` to its matching ``]``; brackets inside Python string literals and
``#`` comments do not count. Every token carries its `Span`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .errors import LRPSyntaxError, Span

TokenKind = Literal["(", ")", "name", "int", "->", "*->", ":=", "block", "eof"]

OPENERS = "([{"
CLOSERS = ")]}"


@dataclass(frozen=True, slots=True)
class Token:
    kind: TokenKind
    text: str
    span: Span
    # For blocks: 0-based column of the first character after "[".
    first_column: int = 0


def normalize_newlines(text: str) -> str:
    """Accept ``\\n``, ``\\r\\n`` and lone ``\\r`` (old LRP files) alike."""
    return text.replace("\r\n", "\n").replace("\r", "\n")


def _is_name_char(char: str) -> bool:
    return char.isalnum() or char in "_-"


class Lexer:
    """Scans normalised text into a list of tokens (see `tokenize`)."""

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.filename = filename
        self.pos = 0
        self.line = 1
        self.line_start = 0

    def error(self, message: str, line: int, column: int, hint: str | None = None) -> LRPSyntaxError:
        return LRPSyntaxError(
            message, line, column, filename=self.filename, source=self.text, hint=hint
        )

    @property
    def column(self) -> int:
        return self.pos - self.line_start + 1

    def advance(self) -> str:
        char = self.text[self.pos]
        self.pos += 1
        if char == "\n":
            self.line += 1
            self.line_start = self.pos
        return char

    def tokens(self) -> list[Token]:
        found: list[Token] = []
        text = self.text
        while True:
            self.skip_space_and_comments()
            if self.pos >= len(text):
                found.append(Token("eof", "", Span.point(self.line, self.column)))
                return found
            char = text[self.pos]
            line, column = self.line, self.column
            if char in "()":
                self.advance()
                kind: TokenKind = "(" if char == "(" else ")"
                found.append(Token(kind, char, Span(line, column, line, column + 1)))
            elif char == "[":
                found.append(self.block())
            elif text.startswith("*->", self.pos):
                self.pos += 3
                found.append(Token("*->", "*->", Span(line, column, line, column + 3)))
            elif text.startswith("->", self.pos):
                self.pos += 2
                found.append(Token("->", "->", Span(line, column, line, column + 2)))
            elif text.startswith(":=", self.pos):
                self.pos += 2
                found.append(Token(":=", ":=", Span(line, column, line, column + 2)))
            elif _is_name_char(char):
                found.append(self.name())
            elif char == "]":
                raise self.error("unexpected ']' outside a block", line, column)
            else:
                raise self.error(f"unexpected character {char!r}", line, column)

    def skip_space_and_comments(self) -> None:
        text = self.text
        while self.pos < len(text):
            char = text[self.pos]
            if char.isspace():
                self.advance()
            elif char == ";":
                while self.pos < len(text) and text[self.pos] != "\n":
                    self.pos += 1
            else:
                return

    def name(self) -> Token:
        text = self.text
        start = self.pos
        line, column = self.line, self.column
        while self.pos < len(text) and _is_name_char(text[self.pos]):
            if text.startswith("->", self.pos) and self.pos > start:
                break
            self.pos += 1
        word = text[start:self.pos]
        kind: TokenKind = "int" if word.isdigit() else "name"
        return Token(kind, word, Span(line, column, line, column + len(word)))

    def block(self) -> Token:
        """Scan ``[ ... ]`` with Python-aware bracket matching."""
        text = self.text
        line, column = self.line, self.column
        self.advance()  # the "["
        content_start = self.pos
        first_column = len(text[self.line_start:self.pos].expandtabs(8))
        stack: list[str] = []
        comment_bracket: tuple[int, int] | None = None
        while self.pos < len(text):
            char = text[self.pos]
            if char in "'\"":
                self.string_literal()
                continue
            if char == "#":
                while self.pos < len(text) and text[self.pos] != "\n":
                    if text[self.pos] == "]" and not stack and comment_bracket is None:
                        comment_bracket = (self.line, self.column)
                    self.pos += 1
                continue
            if char in OPENERS:
                stack.append(char)
            elif char in CLOSERS:
                if stack:
                    stack.pop()
                elif char == "]":
                    content = text[content_start:self.pos]
                    self.advance()
                    span = Span(line, column, self.line, self.column)
                    return Token("block", content, span, first_column)
            self.advance()
        hint = None
        if comment_bracket is not None:
            hint = (
                f"note: the ']' at {comment_bracket[0]}:{comment_bracket[1]} is inside a "
                "'#' comment, which runs to the end of its line, so it does not close the block"
            )
        raise self.error("unterminated block: this '[' has no matching ']'", line, column, hint)

    def string_literal(self) -> None:
        """Skip a Python string literal (prefixes are plain name characters before it)."""
        text = self.text
        line, column = self.line, self.column
        quote = text[self.pos]
        triple = text.startswith(quote * 3, self.pos)
        delimiter = quote * 3 if triple else quote
        for _ in delimiter:
            self.advance()
        while self.pos < len(text):
            if text[self.pos] == "\\":
                self.advance()
                if self.pos < len(text):
                    self.advance()
                continue
            if text.startswith(delimiter, self.pos):
                for _ in delimiter:
                    self.advance()
                return
            if not triple and text[self.pos] == "\n":
                break
            self.advance()
        raise self.error("unterminated string literal in block", line, column)


def tokenize(text: str, filename: str = "<program>") -> list[Token]:
    """Tokens of already-normalised text, ending with an ``eof`` token."""
    return Lexer(text, filename).tokens()
