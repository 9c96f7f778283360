"""A Pygments lexer for LRP, registered through the ``pygments.lexers`` entry point, so
``pygmentize -l lrp``, Sphinx and MkDocs highlight ``.lrp`` text, with Python inside blocks.

It never fails: half-typed or broken programs are highlighted as far as they go.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from pygments.lexer import Lexer
from pygments.lexers.python import PythonLexer
from pygments.token import (
    Comment,
    Error,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    String,
    Text,
    Whitespace,
    _TokenType,
)

CLAUSES = ("machine", "state", "var", "event", "on", "eps", "ontime", "spawn", "onentry",
           "running", "onexit", "import", "export")
_OUTSIDE = re.compile(
    r"(?P<comment>;[^\n]*)|(?P<space>\s+)|(?P<open>\()|(?P<close>\))|(?P<block>\[)"
    r"|(?P<string>'[^'\n]*'|\"[^\"\n]*\")|(?P<operator>\*->|->|:=)"
    r"|(?P<number>\d+(?:\.\d+)?(?![\w-]))|(?P<name>(?:\w|-(?!>))+)"
    r"|(?P<other>.)", re.S)
_IN_BLOCK = re.compile(r"[\[\](){}'\"#]")
_STRING = re.compile(r"""(?:[rRbBuUfF]{0,2})('''|\"\"\"|'|")""")


def block_end(text: str, start: int) -> int:
    """The offset of the ``]`` closing the block whose ``[`` is at `start` (brackets inside
    Python strings and comments do not count), or ``len(text)`` if it is never closed."""
    depth = 0
    pos = start + 1
    while True:
        match = _IN_BLOCK.search(text, pos)
        if match is None:
            return len(text)
        char, pos = match.group(), match.start()
        if char in "'\"":
            pos = _string_end(text, pos)
            continue
        if char == "#":
            newline = text.find("\n", pos)
            pos = len(text) if newline < 0 else newline
            continue
        if char in "([{":
            depth += 1
        elif depth > 0:
            depth -= 1
        elif char == "]":
            return pos
        pos += 1


def _string_end(text: str, pos: int) -> int:
    quote = text[pos:pos + 3] if text[pos:pos + 3] in ("'''", '"""') else text[pos]
    index = pos + len(quote)
    while index < len(text):
        if text[index] == "\\":
            index += 2
            continue
        if text.startswith(quote, index):
            return index + len(quote)
        if len(quote) == 1 and text[index] == "\n":
            return index
        index += 1
    return len(text)


class LRPLexer(Lexer):  # type: ignore[misc]  # pygments has no type information
    """LRP: s-expression clauses, names, numbers and arrows; Python between ``[`` and ``]``."""

    name = "LRP"
    aliases = ["lrp"]
    filenames = ["*.lrp"]
    mimetypes = ["text/x-lrp"]
    url = "https://github.com/lrp-project/lrp"

    def get_tokens_unprocessed(
        self, text: str
    ) -> Iterator[tuple[int, _TokenType, str]]:
        python = PythonLexer(**self.options)
        pos = 0
        after_open = False
        while pos < len(text):
            match = _OUTSIDE.match(text, pos)
            assert match is not None  # `other` matches any character
            kind, value = match.lastgroup, match.group()
            if kind == "block":
                end = block_end(text, pos)
                yield pos, Punctuation, "["
                for offset, inner, part in python.get_tokens_unprocessed(text[pos + 1:end]):
                    yield pos + 1 + offset, inner, part
                if end < len(text):
                    yield end, Punctuation, "]"
                pos = end + 1
                after_open = False
                continue
            if kind == "name":
                token: _TokenType = Keyword if after_open and value in CLAUSES else Name.Variable
            else:
                token = {"comment": Comment.Single, "space": Whitespace, "open": Punctuation,
                         "close": Punctuation, "operator": Operator, "string": String.Single,
                         "number": Number.Integer,
                         "other": Error}.get(kind or "", Text)
            if kind != "space":
                after_open = kind == "open"
            yield pos, token, value
            pos = match.end()
