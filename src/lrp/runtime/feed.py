"""A bounded, numbered log of what a run told its subscribers, read from any thread.

The interpreter's thread appends (a subscriber must be cheap); any number of readers ask
for what came after the last number they saw. The lock is held only to copy references,
never during a step, so a reader never waits for the run and the run never waits for a
slow reader: when a reader falls behind by more than the log holds, it is told how many
items it missed.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Generic, TypeVar

T = TypeVar("T")


class Feed(Generic[T]):
    """The last `capacity` items, numbered 1, 2, 3, ... in order of arrival."""

    def __init__(self, capacity: int = 1000) -> None:
        self._items: deque[T] = deque(maxlen=capacity)
        self._last = 0  # number of the newest item
        self._lock = threading.Lock()

    @property
    def last(self) -> int:
        """The number of the newest item (0 when empty)."""
        return self._last

    def append(self, item: T) -> None:
        with self._lock:
            self._items.append(item)
            self._last += 1

    def __call__(self, item: T) -> None:
        """As a subscriber: append."""
        self.append(item)

    def since(self, seen: int, limit: int | None = None) -> tuple[list[T], int, int]:
        """Items after number `seen` (at most the newest `limit`): (items, the number of
        the newest one, how many were missed because they are no longer held)."""
        with self._lock:
            last = self._last
            count = last - seen
            if count <= 0:
                return [], last, 0
            held = len(self._items)
            take = min(count, held) if limit is None else min(count, held, limit)
            items = list(self._items)[held - take:] if take else []
        return items, last, count - take
