"""What waits to be sent to one page: bounded, and never blocking the sender.

Messages where only the newest counts (`text`, `program`, `check`, `breakpoints`) replace
the one still waiting; replies (`error`, `pong`, `update`, `saved`) are kept up to a few
per type, the oldest dropped first. So a page that reads slowly, or floods the server with
garbage, costs a bounded amount of memory, and the run never waits for it.
"""

from __future__ import annotations

from collections import deque
from typing import Any

LATEST_ONLY = frozenset({"text", "program", "check", "breakpoints"})
KEEP = {"error": 32, "pong": 8, "update": 16, "saved": 8}
DEFAULT_KEEP = 16


class Outbox:
    """An ordered, bounded queue of messages for one page."""

    def __init__(self) -> None:
        self._items: deque[dict[str, Any]] = deque()
        self.dropped = 0

    def __len__(self) -> int:
        return len(self._items)

    def put(self, message: dict[str, Any]) -> None:
        kind = message.get("type")
        if kind in LATEST_ONLY:
            before = len(self._items)
            self._items = deque(m for m in self._items if m.get("type") != kind)
            self.dropped += before - len(self._items)
        else:
            keep = KEEP.get(str(kind), DEFAULT_KEEP)
            same = [m for m in self._items if m.get("type") == kind]
            if len(same) >= keep:
                self._items.remove(same[0])
                self.dropped += 1
        self._items.append(message)

    def drain(self) -> list[dict[str, Any]]:
        items = list(self._items)
        self._items.clear()
        return items
