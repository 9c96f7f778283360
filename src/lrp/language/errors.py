"""Positions and user-facing problems of the language layer.

Every problem found in program text is data: a position plus a message. `Diagnostic`
renders it in the compiler format editors understand (``file:line:col: severity: message``),
followed by a one-line excerpt with a caret; `LRPSyntaxError` is the exception carrying one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple


class Span(NamedTuple):
    """A region of program text: 1-based line and column of its start and (exclusive) end.

    A named tuple, because a parse makes tens of thousands of them.
    """

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def point(line: int, column: int) -> Span:
        return Span(line, column, line, column + 1)

    def to(self, other: Span) -> Span:
        """The span from the start of this one to the end of `other`."""
        return Span(self.line, self.column, other.end_line, other.end_column)


def excerpt(source: str | None, line: int, column: int, width: int = 1) -> str:
    """The source line at `line`, with a caret line under `column` (both 1-based)."""
    if not source:
        return ""
    lines = source.splitlines()
    if not 1 <= line <= len(lines):
        return ""
    text = lines[line - 1].expandtabs(8)
    indent = " " * max(column - 1, 0)
    carets = "^" * max(1, min(width, max(len(text) - column + 1, 1)))
    return f"    {text}\n    {indent}{carets}"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A problem in a program text, with its position; ``str()`` renders it for a terminal."""

    severity: str  # "error" or "warning"
    message: str
    line: int
    column: int
    filename: str = "<program>"
    source: str | None = None
    width: int = 1
    hint: str | None = None

    def headline(self) -> str:
        return f"{self.filename}:{self.line}:{self.column}: {self.severity}: {self.message}"

    def __str__(self) -> str:
        parts = [self.headline()]
        shown = excerpt(self.source, self.line, self.column, self.width)
        if shown:
            parts.append(shown)
        if self.hint:
            parts.append(f"  {self.hint}")
        return "\n".join(parts)


class LRPSyntaxError(Exception):
    """The program text is not a valid LRP program.

    `message`, `line` and `column` (1-based) say what and where; ``str()`` shows the
    position, the message and a one-line excerpt with a caret.
    """

    def __init__(
        self,
        message: str,
        line: int,
        column: int,
        *,
        filename: str = "<program>",
        source: str | None = None,
        width: int = 1,
        hint: str | None = None,
    ) -> None:
        self.message = message
        self.line = line
        self.column = column
        self.filename = filename
        self.diagnostic = Diagnostic(
            "error", message, line, column, filename, source, width, hint
        )
        super().__init__(str(self.diagnostic))

    def __str__(self) -> str:
        return str(self.diagnostic)
