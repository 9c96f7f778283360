"""Interpreter time: the clock less the time spent paused, and the delay between steps.

Paused time does not count towards `ontime`. A single step taken while paused counts as one
step period (`paused_step_ms`: the run delay, or 10 ms when that is 0), so stepping a paused
program lets timeouts progress exactly as running it would.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from .clock import Clock

DEFAULT_PAUSED_STEP_MS = 10.0


def milliseconds(what: str, value: float) -> float:
    """`value` as a duration in ms, or ValueError naming `what` when it is not one."""
    number = float(value)
    if not math.isfinite(number) or number < 0:
        raise ValueError(f"{what} must be a finite number of ms >= 0, got {value!r}")
    return number


class TimeControl:
    """Owns the mapping from clock time to interpreter time."""

    def __init__(self, clock: Clock) -> None:
        self.clock = clock
        self.delay_ms = 0.0
        self.paused_step_ms: float | None = None
        #: Interpreter time is the clock's reading (or `frozen_at`) less this (read by the
        #: interpreter's step and compiled steps, which write `now` out).
        self.offset = clock.now()
        #: The clock reading when paused, else None (read by the interpreter's step: while
        #: no step runs, paused is the same as this being set).
        self.frozen_at: float | None = None
        self._pause_after_step = False  # inside a step taken while paused

    @property
    def paused(self) -> bool:
        return self.frozen_at is not None or self._pause_after_step

    def now(self) -> float:
        if self.frozen_at is not None:
            return self.frozen_at - self.offset
        return self.clock.now() - self.offset

    def pause(self) -> None:
        self._pause_after_step = False
        if self.frozen_at is None:
            self.frozen_at = self.clock.now()

    def resume(self) -> None:
        """Let time run again (inside a paused step: once that step is over)."""
        self._pause_after_step = False
        if self.frozen_at is not None:
            self.offset += self.clock.now() - self.frozen_at
            self.frozen_at = None

    def step_period(self) -> float:
        if self.paused_step_ms is not None:
            return self.paused_step_ms
        return self.delay_ms if self.delay_ms > 0 else DEFAULT_PAUSED_STEP_MS

    @contextmanager
    def stepping(self) -> Iterator[None]:
        """Around one step: while paused, let one step period (plus the step's own time,
        e.g. an lrp.sleep) pass, then freeze again, unless the step itself resumed."""
        if self.frozen_at is None:
            yield
            return
        frozen_time = self.frozen_at - self.offset
        self.offset = self.clock.now() - (frozen_time + self.step_period())
        self.frozen_at = None
        self._pause_after_step = True
        try:
            yield
        finally:
            if self._pause_after_step:
                self._pause_after_step = False
                self.frozen_at = self.clock.now()

    def wait_delay(self, stopping: threading.Event) -> None:
        """Spend the delay between two steps on the clock, in slices so `stop()` and a
        changed delay take effect quickly."""
        remaining = self.delay_ms
        while remaining > 0 and not stopping.is_set():
            chunk = min(remaining, 50.0)
            self.clock.sleep(chunk)
            remaining = min(remaining - chunk, self.delay_ms)
