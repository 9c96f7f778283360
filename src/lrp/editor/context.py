"""Where the cursor is in a clause, for completion: read the text before it, tolerating
half-typed programs (no parse needed)."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .highlight import block_end

_WORD = re.compile(r"(?:\w|-(?!>))+|\*->|->|:=|[()\[;]")


@dataclass(frozen=True, slots=True)
class Context:
    """The innermost clause around the cursor: its keyword, the words of it before the cursor
    (the keyword excluded; `partial` is the word being typed), and the machine path of the
    enclosing ``(machine ...)`` clauses."""

    keyword: str
    words: tuple[str, ...]
    partial: str
    machine_path: str


def context_at(text: str, offset: int) -> Context | None:
    """The clause the cursor at `offset` sits in, or None (inside a block or a comment, or
    at top level outside any clause)."""
    stack: list[list[str]] = []
    pos = 0
    while pos < offset:
        match = _WORD.search(text, pos, offset)
        if match is None:
            break
        token = match.group()
        if token == ";":
            newline = text.find("\n", match.start())
            if newline < 0 or newline >= offset:
                return None
            pos = newline + 1
            continue
        if token == "[":
            end = block_end(text, match.start())
            if end >= offset:
                return None
            pos = end + 1
            continue
        if token == "(":
            stack.append([])
        elif token == ")":
            if stack:
                stack.pop()
        elif stack:
            stack[-1].append(token)
        pos = match.end()
    if not stack or not stack[-1]:
        return None
    words = stack[-1]
    partial = ""
    if words and offset > 0 and re.match(r"[\w-]", text[offset - 1]):
        partial = words[-1]
        words = words[:-1]
    if not words:
        return None  # typing the keyword itself
    named = [(w[0], w[1]) for w in stack[:-1] if len(w) > 1 and w[0] in ("machine", "state")]
    last = max((i for i, (kind, _) in enumerate(named) if kind == "machine"), default=-1)
    path = "/".join(name for _, name in named[: last + 1])
    if words[0] == "machine":
        return None
    return Context(words[0], tuple(words[1:]), partial, path)
