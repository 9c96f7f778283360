"""`Interpreter.watch_blocks`: a caller's action about a block that is still busy, from the
process's watchdog thread (what `lrp run`'s slow-block warning and a UI's "stuck in block X at
line L" build on), and `running_block()` saying what, where, line and column."""

from __future__ import annotations

import threading
import time

import pytest

import lrp
from lrp.runtime.interrupts import RunningBlock


def test_the_action_sees_a_block_that_does_not_return_while_it_runs():
    """The block spins until the watchdog's action lets it go (a real thread, no sleeps)."""
    released = threading.Event()
    seen: list[tuple[RunningBlock, float]] = []

    def release(block: RunningBlock, busy_ms: float) -> None:
        seen.append((block, busy_ms))
        released.set()

    program = ("(machine m\n  (state a (running [\n"
               "    deadline = time.monotonic() + 30\n"
               "    while not released.is_set() and time.monotonic() < deadline: pass])))\n"
               "(spawn m a)\n")
    it = lrp.Interpreter(program, bindings={"released": released, "time": time})
    stop = it.watch_blocks(20, release)
    try:
        it.step()
    finally:
        stop()
    assert released.is_set(), "the watchdog never saw the block while it ran"
    block, busy_ms = seen[0]
    assert (block.where, block.path, block.line, block.column) == (
        "running of state 'a'", "m", 2, 21)
    assert busy_ms > 20
    assert it.running_block() is None


def test_a_bad_limit_is_refused():
    it = lrp.Interpreter("(machine m (state a))\n(spawn m a)\n")
    with pytest.raises(ValueError, match="limit_ms"):
        it.watch_blocks(float("nan"), lambda block, busy: None)
