""""Did you mean" suggestions and name listings for diagnostics, in bounded time.

`Names` indexes a set of declared names once: membership is a set lookup, and a suggestion
for a missing name is looked for only among a bounded set of candidates (all names when there
are few; otherwise the names within one deletion of it), so a checker can ask for one per
unknown name without scanning a machine of 20,000 states every time.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence

MAX_LISTED = 12
MAX_CANDIDATES = 200
CUTOFF = 0.6


def closest(wanted: str, names: Sequence[str]) -> str | None:
    """The one of `names` that `wanted` is most likely a misspelling of, if any."""
    return Names(names).closest(wanted)


def did_you_mean(wanted: str, names: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of `names`, or an empty string."""
    return Names(names).did_you_mean(wanted)


def listing(names: Iterable[str]) -> str:
    """Names for a hint, in declaration order: ``a, b, c`` (shortened when very long)."""
    shown: list[str] = []
    seen: set[str] = set()
    extra = 0
    for name in names:
        if name in seen:
            continue
        seen.add(name)
        if len(shown) < MAX_LISTED:
            shown.append(name)
        else:
            extra += 1
    if extra:
        return ", ".join(shown) + f", ... ({extra} more)"
    return ", ".join(shown)


def _deletions(name: str) -> set[str]:
    """`name` and every string one character deletion away from it."""
    return {name} | {name[:i] + name[i + 1:] for i in range(len(name))}


class Names:
    """Declared names, in declaration order, indexed for lookup and suggestions."""

    __slots__ = ("_by_deletion", "_listing", "_suggested", "declared", "names")

    def __init__(self, names: Iterable[str]) -> None:
        self.names: tuple[str, ...] = tuple(dict.fromkeys(names))
        #: The names as a set, for a membership test in a loop without a method call.
        self.declared: frozenset[str] = frozenset(self.names)
        self._by_deletion: dict[str, list[str]] | None = None
        self._suggested: dict[str, str | None] = {}
        self._listing: str | None = None

    def __contains__(self, name: object) -> bool:
        return name in self.declared

    def __len__(self) -> int:
        return len(self.names)

    def __bool__(self) -> bool:
        return bool(self.names)

    def listing(self) -> str:
        """`listing` of these names, computed once."""
        if self._listing is None:
            self._listing = listing(self.names)
        return self._listing

    def closest(self, wanted: str) -> str | None:
        """`wanted` itself if declared, else its most likely intended name (or None)."""
        if wanted in self.declared:
            return wanted
        if wanted not in self._suggested:
            candidates = self._candidates(wanted)
            close = difflib.get_close_matches(wanted, candidates, n=1, cutoff=CUTOFF)
            self._suggested[wanted] = close[0] if close else None
        return self._suggested[wanted]

    def did_you_mean(self, wanted: str) -> str:
        """`` (did you mean 'x'?)`` for a missing `wanted`, or an empty string."""
        close = None if wanted in self.declared else self.closest(wanted)
        return f" (did you mean '{close}'?)" if close else ""

    def _candidates(self, wanted: str) -> list[str]:
        """A bounded candidate set: every name if there are few, else the names that share a
        one-deletion variant with `wanted` (one edit or transposition apart), in order."""
        if len(self.names) <= MAX_CANDIDATES:
            return list(self.names)
        if self._by_deletion is None:
            index: dict[str, list[str]] = {}
            for name in self.names:
                for variant in _deletions(name):
                    index.setdefault(variant, []).append(name)
            self._by_deletion = index
        found: dict[str, None] = {}
        for variant in _deletions(wanted):
            for name in self._by_deletion.get(variant, ()):
                found[name] = None
                if len(found) >= MAX_CANDIDATES:
                    return list(found)
        return list(found)
