"""How much wall time a run spends between two steps: the pacers a `Runner` is given.

A pacer only computes the wait; the runner does the waiting, so commands that arrive
meanwhile (pause, a new delay) are still applied at once. Only the wall clock
(`time.perf_counter`) is read here, and it can be injected for tests.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Protocol

#: Falling further behind real time than this (ms of wall time) resets the pacing, rather
#: than rushing through the backlog.
MAX_LAG_MS = 1000.0

#: The simulation speeds a page offers: real time x1 ... x10, or as fast as possible.
MIN_SPEED, MAX_SPEED = 1.0, 10.0


class Pacer(Protocol):
    """Given the clock of the run after a step (`now_ms`), the seconds of wall time to wait
    before the next one. A pacer may also have a `free` attribute: while it is true, `pace`
    would return 0 whatever the clock, and a runner does not ask."""

    def pace(self, now_ms: float) -> float: ...


class Pacing:
    """The pacer of every run: `delay_ms` of wall time after each step, and, when `speed`
    is finite, run time going at most `speed` times as fast as wall time (the simulator's
    real-time factor; infinite: as fast as possible). Both may change while running."""

    def __init__(self, delay_ms: float = 0.0, speed: float = math.inf,
                 wall: Callable[[], float] = time.perf_counter) -> None:
        self._wall = wall
        self._delay_ms = delay_ms
        self._speed = speed
        self._origin: tuple[float, float] | None = None  # (wall s, run ms) of the reference
        self.free = False
        self._refresh()

    @property
    def delay_ms(self) -> float:
        return self._delay_ms

    @delay_ms.setter
    def delay_ms(self, value: float) -> None:
        self._delay_ms = value
        self._refresh()

    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        if not value > 0:
            raise ValueError(f"speed must be a positive factor or infinite, got {value!r}")
        self._speed = value
        self._origin = None  # measure the new factor from the next step on
        self._refresh()

    def _refresh(self) -> None:
        #: True while `pace` is always 0 (no delay, infinite speed): a runner need not ask.
        #: Kept as a plain attribute, read after every step, and set whenever either changes.
        self.free = self._delay_ms <= 0 and math.isinf(self._speed)

    def pace(self, now_ms: float) -> float:
        wait = self._delay_ms / 1000.0
        if math.isinf(self._speed):
            return wait
        wall = self._wall()
        if self._origin is None:
            self._origin = (wall, now_ms)
            return wait
        wall_origin, run_origin = self._origin
        ahead = wall_origin + (now_ms - run_origin) / self._speed / 1000.0 - wall
        if -ahead * 1000.0 > MAX_LAG_MS:
            self._origin = (wall, now_ms)
        return max(wait, ahead)

    def rebase(self) -> None:
        """Forget the reference point (after a pause: do not rush to catch up)."""
        self._origin = None


def parse_speed_factor(value: object) -> float:
    """A page's speed: a number from 1 to 10, or ``"max"`` (infinite); ValueError else."""
    if isinstance(value, str) and value.lower() == "max":
        return math.inf
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"speed must be a number from 1 to 10 or \"max\", got {value!r}")
    if not MIN_SPEED <= value <= MAX_SPEED:
        raise ValueError(f"speed must be from {MIN_SPEED:g} to {MAX_SPEED:g}, got {value!r}")
    return float(value)
