"""Where interpreter time comes from: a small protocol and two clocks.

Only the clocks touch real time. `ManualClock` moves when told, so tests and the simulator
run "wait 500 ms" in no time; `MonotonicClock` reads the system's monotonic clock.
"""

from __future__ import annotations

import math
import time
from typing import Protocol, runtime_checkable


@runtime_checkable
class Clock(Protocol):
    """A source of time in milliseconds. `sleep` lets that much time pass."""

    def now(self) -> float: ...

    def sleep(self, ms: float) -> None: ...


class ManualClock:
    """A clock that moves only when told: `advance(ms)`, or `sleep(ms)` which advances."""

    def __init__(self, start_ms: float = 0.0) -> None:
        self._now = float(start_ms)

    def now(self) -> float:
        return self._now

    def advance(self, ms: float) -> None:
        if not math.isfinite(ms) or ms < 0:
            raise ValueError(f"a clock moves forward by a finite amount: advance({ms})")
        self._now += ms

    def sleep(self, ms: float) -> None:
        self.advance(ms if ms > 0 else 0.0)

    def __repr__(self) -> str:
        return f"ManualClock(now={self._now} ms)"


class MonotonicClock:
    """Real time from `time.monotonic`, starting at 0 when created."""

    def __init__(self) -> None:
        self._origin = time.monotonic()

    def now(self) -> float:
        return (time.monotonic() - self._origin) * 1000.0

    def sleep(self, ms: float) -> None:
        if ms > 0:
            time.sleep(ms / 1000.0)
