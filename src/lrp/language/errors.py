"""Positions and user-facing problems of the language layer.

Every problem found in program text is data: a position, a code and a message. `Diagnostic`
renders it in the compiler format editors understand (``file:line:col: severity: message``),
followed by an excerpt with a caret (rendered late, from the text, clipped around the column)
; `LRPSyntaxError` is the exception carrying one. `Codes` are shared by the checker's
diagnostics and the runtime's notification kinds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

EXCERPT_WIDTH = 100  # widest excerpt line printed; longer lines are clipped around the column
EXCERPT_BEFORE = 40  # characters kept before the column when a line is clipped
ELLIPSIS = "..."


class Span(NamedTuple):
    """A region of program text: 1-based line and column of its start and (exclusive) end,
    and the file it is in when that is an imported module (`file`).

    A named tuple, because a parse makes tens of thousands of them.
    """

    line: int
    column: int
    end_line: int
    end_column: int
    file: str | None = None  # None: the program's own file; an imported module's path else

    @staticmethod
    def point(line: int, column: int) -> Span:
        return Span(line, column, line, column + 1)

    def to(self, other: Span) -> Span:
        """The span from the start of this one to the end of `other`."""
        return Span(self.line, self.column, other.end_line, other.end_column, self.file)


class Codes:
    """Codes of problems, shared by `lrp check` diagnostics, syntax errors and the runtime's
    notification kinds (a checker's ``missing-state`` is the run's ``missing-state``)."""

    SYNTAX_ERROR = "syntax-error"
    MISSING_EVENT = "missing-event"
    MISSING_STATE = "missing-state"
    MISSING_MACHINE = "missing-machine"
    MISSING_VARIABLE = "missing-variable"
    DUPLICATE_SPAWN = "duplicate-spawn"
    UNREACHABLE_STATE = "unreachable-state"
    UNSPAWNED_MACHINE = "unspawned-machine"
    UNUSED_EVENT = "unused-event"
    PYTHON_WARNING = "python-warning"  # a compile warning of Python's in a block
    MISSING_MODULE = "missing-module"
    IMPORT_CYCLE = "import-cycle"
    MISSING_EXPORT = "missing-export"
    PRIVATE_MACHINE = "private-machine"
    DUPLICATE_NAME = "duplicate-name"


def source_line(source: str, line: int) -> str | None:
    """Line `line` (1-based) of `source`, without its newline; None if there is none."""
    start = 0
    for _ in range(line - 1):
        found = source.find("\n", start)
        if found < 0:
            return None
        start = found + 1
    if start > len(source) or (start == len(source) and line > 1):
        return None
    end = source.find("\n", start)
    text = source[start:] if end < 0 else source[start:end]
    return text.rstrip("\r")


def excerpt(source: str | None, line: int, column: int, width: int = 1) -> str:
    """The source line at `line` with a caret line under `column` (both 1-based).

    Lines wider than `EXCERPT_WIDTH` are clipped around the column, with ``...`` marking
    what was cut; tabs are expanded in the line and in the caret's indent alike.
    """
    if not source or line < 1:
        return ""
    text = source_line(source, line)
    if text is None:
        return ""
    index = min(max(column - 1, 0), len(text))
    start = 0
    if len(text) > EXCERPT_WIDTH:
        start = max(0, min(index - EXCERPT_BEFORE, len(text) - EXCERPT_WIDTH))
    stop = min(len(text), start + EXCERPT_WIDTH)
    head = ELLIPSIS if start > 0 else ""
    tail = ELLIPSIS if stop < len(text) else ""
    before = head + text[start:index]
    shown = before + text[index:stop]
    expanded_before = before.expandtabs(8)
    expanded = shown.expandtabs(8)
    room = max(len(expanded) - len(expanded_before), 1)
    carets = "^" * max(1, min(width, room))
    return f"    {expanded}{tail}\n    {' ' * len(expanded_before)}{carets}"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A problem in a program text, with its position and `code`; ``str()`` renders it for a
    terminal.

    `source` is only the text the excerpt is rendered from when printed: it takes no part in
    equality or ``repr``, so a diagnostic is a small value whatever the size of its program.
    `span`, when known, is the exact region (possibly several lines); `width` is the caret
    width on the first line.
    """

    severity: str  # "error" or "warning"
    message: str
    line: int
    column: int
    filename: str = "<program>"
    source: str | None = field(default=None, compare=False, repr=False)
    width: int = 1
    hint: str | None = None
    code: str = ""
    span: Span | None = None

    @property
    def region(self) -> Span:
        """The exact region: `span`, or `width` characters from the position."""
        if self.span is not None:
            return self.span
        return Span(self.line, self.column, self.line, self.column + max(self.width, 1))

    def headline(self) -> str:
        return f"{self.filename}:{self.line}:{self.column}: {self.severity}: {self.message}"

    def render(self, source: str | None = None) -> str:
        """Headline, excerpt (from `source`, else the text it was made from) and hint."""
        parts = [self.headline()]
        shown = excerpt(source if source is not None else self.source,
                        self.line, self.column, self.width)
        if shown:
            parts.append(shown)
        if self.hint:
            parts.append(f"  {self.hint}")
        return "\n".join(parts)

    def __str__(self) -> str:
        return self.render()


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
        code: str = Codes.SYNTAX_ERROR,
    ) -> None:
        self.message = message
        self.line = line
        self.column = column
        self.filename = filename
        self.diagnostic = Diagnostic(
            "error", message, line, column, filename, source, width, hint, code,
        )
        super().__init__(self.diagnostic.headline())

    def __str__(self) -> str:
        return str(self.diagnostic)
