"""How `lrp run` drives the one run loop (`lrp.runtime.runner.Runner`): its stop limits,
the saved edits of ``--watch``, and the pacing its options ask for.

The loop itself (stepping, the backend's world moving on, pacing wall time) lives in the
runtime, shared with `lrp edit`; this module only says when `lrp run` stops and what it does
between steps. `run` is called on the main thread, so Ctrl-C reaches it.
"""

from __future__ import annotations

import math
import queue
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..language import Program
from ..runtime import Interpreter
from ..runtime.backend import RobotBackend
from ..runtime.interrupts import RunningBlock
from ..runtime.pacing import Pacer, Pacing
from ..runtime.runner import Runner
from .report import Tally

if TYPE_CHECKING:
    from .watch import Edit

Observer = Callable[[Any], None]


def no_pacing() -> Pacing:
    """As fast as possible: manual clocks and ``--speed max``."""
    return Pacing()


def fixed_delay(delay_ms: float) -> Pacing:
    """The paper's delay between two steps, in real time."""
    return Pacing(delay_ms=delay_ms)


def real_time_factor(speed: float) -> Pacing:
    """Simulated time runs `speed` times as fast as wall time (``--speed``; inf: max)."""
    return Pacing(speed=speed) if not math.isinf(speed) else Pacing()


@dataclass(frozen=True, slots=True)
class Limits:
    """When to stop: after `ticks` steps, once interpreter time reaches `duration_ms`, or
    once the state path `tally.until` has become active (none: run until Ctrl-C); when two
    are reached at once, the state is the reason given."""

    ticks: int | None = None
    duration_ms: float | None = None


def make_runner(
    program: Program,
    backend: RobotBackend,
    observers: Sequence[Observer],
    *,
    step_ms: float,
    pacer: Pacer,
    limits: Limits,
    tally: Tally,
    edits: queue.Queue[Edit] | None = None,
    say: Callable[[str], None] = print,
    breakpoints: Sequence[str] = (),
    update_policy: str = "local",
    holding: Callable[[], AbstractContextManager[None]] = nullcontext,
    block_timeout_ms: float | None = None,
    slow_blocks: SlowBlockWarnings | None = None,
) -> Runner:
    """The runner of one `lrp run`: `observers` subscribed before the program starts;
    `update_policy` is the interpreter's (``local`` or ``paper``).

    Saved edits (`edits`, from ``--watch``) go through `Runner.update` like every other
    live update; each runs inside `holding()`, which lets the observers see the update
    before the records it caused (`lrp.cli.report.InOrder`)."""

    ticks, duration_ms = limits.ticks, limits.duration_ms  # asked before every step

    def stop_reason(runner: Runner) -> str | None:
        if ticks is not None and runner.steps >= ticks:
            return f"--ticks {ticks} reached"
        if duration_ms is not None:
            interpreter = runner.interpreter
            if interpreter is not None and interpreter.time() >= duration_ms:
                return f"--duration {duration_ms / 1000.0:g} s reached"
        return None

    def apply_edits(runner: Runner) -> None:
        """Hand saved versions of the file to the runner as live updates (`Runner.update`,
        as `lrp edit` does): it applies them before the next step, and the log shows what
        they did."""
        if edits is None:
            return
        while True:
            try:
                edit = edits.get_nowait()
            except queue.Empty:
                return
            if edit.program is not None:  # linked with its modules by the watcher
                runner.update(edit.program)
            elif edit.text is not None:
                runner.update(edit.text, program.filename)
            elif edit.problem is not None:
                say(edit.problem)

    def make(program: Program, subscribers: Sequence[Observer]) -> Interpreter:
        interpreter = Interpreter(program, backend.bindings(), backend.clock,
                                  subscribers=subscribers, breakpoints=breakpoints,
                                  update_policy=update_policy,
                                  block_timeout_ms=block_timeout_ms)
        attach = getattr(backend, "attach", None)  # backends holding handles (ROS)
        if attach is not None:
            attach(interpreter)
        started = getattr(backend, "started", None)  # a recording backend (--record)
        if started is not None:
            started(interpreter)
        if slow_blocks is not None:
            slow_blocks.watch(interpreter)
        return interpreter

    # Without --watch there is nothing to do between steps, and without --ticks or
    # --duration nothing to ask before each: no call per step for either. The state of
    # --until becoming active stops the runner from the tally (a record, not a step, does).
    # No other thread reads the records (no page), so the runner keeps no feed of them.
    runner = Runner(backend, program, step_ms=step_ms, pacing=pacer, observers=observers,
                    should_stop=stop_reason if ticks is not None or duration_ms is not None
                    else None, between_steps=apply_edits if edits is not None else None,
                    around_update=holding, make=make, live_feed=False)
    if tally.until is not None:
        reason = f"{tally.until} became active"
        tally.on_reached = lambda: runner.stop(reason)
        if tally.reached:
            runner.stop(reason)
    return runner


#: The interpreter's slow-block budget (`Interpreter(slow_block_ms=...)`'s default), and how
#: often a block that is still busy is reported again.
SLOW_BLOCK_MS = 500.0
STILL_BUSY_EVERY_MS = 10_000.0


class SlowBlockWarnings:
    """Warns, while it still runs, about a block busy past the slow-block budget (and again
    every ten seconds it stays busy), through the process's watchdog thread."""

    def __init__(self, filename: str, say: Callable[[str], None]) -> None:
        self.filename = filename
        self.say = say
        self._warned: tuple[RunningBlock, float] | None = None  # the block, busy ms then
        self._stops: list[Callable[[], None]] = []

    def watch(self, interpreter: Interpreter) -> None:
        self._stops.append(interpreter.watch_blocks(SLOW_BLOCK_MS, self.warn))

    def close(self) -> None:
        for stop in self._stops:
            stop()
        self._stops.clear()

    def warn(self, block: RunningBlock, busy_ms: float) -> None:
        """The watchdog's action (on its thread): print, no more than every ten seconds."""
        warned = self._warned
        if warned is not None and warned[0] is block and busy_ms < warned[1] + STILL_BUSY_EVERY_MS:
            return
        self._warned = (block, busy_ms)
        self.say(f"{self.filename}:{block.line}:{block.column}: warning: slow block: "
                 f"{block.where} (line {block.line}) has been busy for {busy_ms / 1000.0:.1f} s"
                 f" and has not returned (budget {SLOW_BLOCK_MS:.0f} ms) [instance {block.path}]")
