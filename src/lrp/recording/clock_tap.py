"""The interpreter's clock as a recording sees it: every reading the program's run took.

On a real clock (ROS time, the monotonic clock) time passes inside a step (a block that
creates a subscriber takes tens of ms, an ``ontime`` check reads the clock after blocks
ran) and between steps. A replay is exact only if its clock returns the very values the
recorded run read. `ClockTap` sits between the interpreter and its clock and keeps the
readings of one segment: the start (the interpreter's construction, up to `started`) or
one step (from the runner's `before_step` to `after_step`), only those of the thread that
runs the interpreter. `segment()` hands them back as interpreter times (ms since the
start, paused time left out), which is what the recording stores and the replay clock
(`lrp.recording.replay.ReplayClock`) returns, one reading after the other.

Reads made for the recording itself (`quietly`) are not kept: the replay does not make them.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TypeVar

from ..runtime.clock import Clock

T = TypeVar("T")


class ClockTap:
    """A `Clock` forwarding to `inner` that keeps the readings of the open segment."""

    def __init__(self, inner: Clock) -> None:
        self.inner = inner
        self._reads: list[float] = []
        self._thread: int | None = None  # the start: any thread (the run's is not known)
        self._open = True
        self._frozen: float | None = None
        self._quiet = 0

    def now(self) -> float:
        frozen = self._frozen
        if frozen is not None:
            return frozen
        value = self.inner.now()
        if self._open and not self._quiet and (
                self._thread is None or threading.get_ident() == self._thread):
            self._reads.append(value)
        return value

    def sleep(self, ms: float) -> None:
        self.inner.sleep(ms)

    def open(self) -> None:
        """A step begins on this thread: keep its readings."""
        self._reads = []
        self._thread = threading.get_ident()
        self._open = True

    def quietly(self, read: Callable[[], T]) -> T:
        """`read()` without keeping the clock readings it makes (the recording's own)."""
        self._quiet += 1
        try:
            return read()
        finally:
            self._quiet -= 1

    def segment(self, time: Callable[[], float], paused: bool = False,
                skip_first: bool = False) -> list[float]:
        """Close the segment; its readings as interpreter times. `time` is the
        interpreter's `time()`, read with the clock held at each reading: the very sum the
        interpreter made (bit for bit). When the interpreter is `paused` now, its time
        stands still, so the readings are shifted by the offset the last one tells.
        `skip_first` leaves out the reading a step taken while paused makes to restart
        time (a replay does not pause)."""
        self._open = False
        reads, self._reads = self._reads, []
        if skip_first:
            reads = reads[1:]
        if not reads:
            return []
        try:
            if paused:
                self._frozen = reads[-1]
                offset = reads[-1] - time()
                times = [value - offset for value in reads]
            else:
                times = []
                for value in reads:
                    self._frozen = value
                    times.append(time())
        finally:
            self._frozen = None
        return [value for value in times if value >= -1e-9]  # none from before the start
