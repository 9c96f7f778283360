"""The run loop of `lrp run`: step the interpreter, let the backend's world move on, pace
wall time, apply saved edits, and stop when a limit is reached.

This loop (through its pacers) is the only part of the command line that sleeps; the
interpreter, the backend and live updates are all driven from the thread that calls `run`.
"""

from __future__ import annotations

import queue
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from ..language import Program
from ..runtime import Interpreter
from ..runtime.backend import RobotBackend
from .report import Tally

if TYPE_CHECKING:
    from .watch import Edit

Observer = Callable[[Any], None]

#: Falling further behind real time than this (ms of wall time) resets the pacing, rather
#: than rushing through the backlog.
MAX_LAG_MS = 1000.0


class Pacer(Protocol):
    """Spends wall time between steps; `now_ms` is the backend's clock after the step."""

    def pace(self, now_ms: float) -> None: ...


class NoPacing:
    """As fast as possible: manual clocks and ``--speed max``."""

    def pace(self, now_ms: float) -> None:
        pass


class FixedDelay:
    """The paper's delay between two steps, in real time."""

    def __init__(self, delay_ms: float) -> None:
        self.delay_ms = delay_ms

    def pace(self, now_ms: float) -> None:
        if self.delay_ms > 0:
            time.sleep(self.delay_ms / 1000.0)


class RealTimeFactor:
    """Simulated time runs `speed` times as fast as wall time (``--speed``)."""

    def __init__(self, speed: float, now_ms: float = 0.0) -> None:
        self.speed = speed
        self._reset(now_ms)

    def _reset(self, now_ms: float) -> None:
        self._wall_origin = time.perf_counter()
        self._clock_origin = now_ms

    def pace(self, now_ms: float) -> None:
        target = self._wall_origin + (now_ms - self._clock_origin) / self.speed / 1000.0
        ahead = target - time.perf_counter()
        if ahead > 0:
            time.sleep(ahead)
        elif -ahead * 1000.0 > MAX_LAG_MS:
            self._reset(now_ms)


@dataclass(frozen=True, slots=True)
class Limits:
    """When to stop: after `ticks` steps, once interpreter time reaches `duration_ms`, or
    once the state path `tally.until` has become active (none: run until Ctrl-C)."""

    ticks: int | None = None
    duration_ms: float | None = None


def start_interpreter(
    program: Program, backend: RobotBackend, observers: Sequence[Observer]
) -> Interpreter:
    """The interpreter for `program`, with `observers` subscribed before the program starts."""
    return Interpreter(program, backend.bindings(), backend.clock, subscribers=observers)


class Runner:
    """Steps `interpreter` until a limit; each step is `step_ms` of backend time."""

    def __init__(
        self,
        interpreter: Interpreter,
        backend: RobotBackend,
        *,
        step_ms: float,
        pacer: Pacer,
        limits: Limits,
        tally: Tally,
        edits: queue.Queue[Edit] | None = None,
        say: Callable[[str], None] = print,
    ) -> None:
        self.interpreter = interpreter
        self.backend = backend
        self.step_ms = step_ms
        self.pacer = pacer
        self.limits = limits
        self.tally = tally
        self.edits = edits
        self.say = say
        self.steps = 0

    def run(self) -> str:
        """Step until a limit is reached; returns why it stopped. Ctrl-C propagates."""
        while True:
            self.apply_edits()
            reason = self.stop_reason()
            if reason is not None:
                return reason
            self.interpreter.step()
            self.steps += 1
            self.backend.after_step(self.step_ms)
            self.pacer.pace(self.backend.clock.now())

    def stop_reason(self) -> str | None:
        limits = self.limits
        if self.tally.reached:
            return f"{self.tally.until} became active"
        if limits.ticks is not None and self.steps >= limits.ticks:
            return f"--ticks {limits.ticks} reached"
        if limits.duration_ms is not None and self.interpreter.time() >= limits.duration_ms:
            return f"--duration {limits.duration_ms / 1000.0:g} s reached"
        return None

    def apply_edits(self) -> None:
        """Apply saved versions of the file as live updates (the log shows what they did)."""
        if self.edits is None:
            return
        while True:
            try:
                edit = self.edits.get_nowait()
            except queue.Empty:
                return
            if edit.text is not None:
                self.interpreter.update(edit.text)
            elif edit.problem is not None:
                self.say(edit.problem)
