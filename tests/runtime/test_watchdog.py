"""The block timeout: the watchdog interrupts a block busy for too long; lrp.sleep does not
count; queries made while a block sleeps answer at once."""

from __future__ import annotations

import gc
import sys
import threading
import weakref

import pytest

import lrp
from lrp.runtime.watchdog import WATCHDOG

JOIN_S = 60.0  # only so a broken build fails instead of hanging

SPIN = """
(var laps := [0])
(machine m (state s (running [
laps = laps + 1
while True:
    pass])))
(spawn m s)
"""


def interrupted(it: lrp.Interpreter) -> list[lrp.Notification]:
    return [n for n in it.notifications if n.kind == "interrupted"]


def test_a_block_busy_longer_than_the_timeout_is_interrupted_and_the_run_goes_on():
    it = lrp.Interpreter(SPIN, clock=lrp.ManualClock(), block_timeout_ms=50)
    it.step()  # returns: the watchdog interrupts the loop
    it.step()
    notes = interrupted(it)
    assert len(notes) == 2 and it.variables()["laps"] == 2
    assert "running of state 's'" in notes[0].message
    assert "longer than the block timeout (50 ms)" in notes[0].message
    assert notes[0].line in (5, 6)


def test_off_by_default_and_switchable():
    it = lrp.Interpreter(SPIN, clock=lrp.ManualClock())
    assert it.block_timeout_ms is None
    it.block_timeout_ms = 30
    it.step()
    assert len(interrupted(it)) == 1
    with pytest.raises(ValueError, match="more than 0 ms"):
        it.block_timeout_ms = 0
    with pytest.raises(ValueError, match="block_timeout_ms must be a finite number"):
        it.block_timeout_ms = float("nan")


class GatedClock:
    """A clock whose sleep waits until the test opens the gate (no real waiting)."""

    def __init__(self) -> None:
        self.now_ms = 0.0
        self.sleeping = threading.Event()
        self.gate = threading.Event()

    def now(self) -> float:
        return self.now_ms

    def sleep(self, ms: float) -> None:
        self.sleeping.set()
        assert self.gate.wait(JOIN_S)
        self.now_ms += ms


SLEEPER = """
(var woke := [0])
(machine m (state s (running [
lrp.sleep(2)
woke = woke + 1])))
(spawn m s)
"""


def test_lrp_sleep_does_not_count_and_queries_during_it_answer_at_once():
    clock = GatedClock()
    it = lrp.Interpreter(SLEEPER, clock=clock, block_timeout_ms=20)
    stepping = threading.Thread(target=it.step, daemon=True)
    stepping.start()
    assert clock.sleeping.wait(JOIN_S)
    # the step sleeps in lrp.sleep(2) until the gate opens; queries do not wait for it
    assert it.active_states() == ["m/s"]
    assert it.variables() == {"woke": 0}
    assert it.snapshot(structure=False)["step"] == 0
    assert it.view().step == 0
    # the watchdog looks many times meanwhile, but the sleep does not count
    running = it.running_block()
    assert running is not None and running.where == "running of state 's'"
    for _ in range(20):
        threading.Event().wait(0.02)  # let the watchdog look, well past 20 ms of real time
    assert interrupted(it) == []
    clock.gate.set()
    stepping.join(JOIN_S)
    assert not stepping.is_alive()
    assert interrupted(it) == [] and it.variables() == {"woke": 1}


def test_an_interpreter_that_is_dropped_leaves_the_watchdog():
    before = WATCHDOG.watching
    it = lrp.Interpreter(SPIN, clock=lrp.ManualClock(), block_timeout_ms=1000)
    assert WATCHDOG.watching == before + 1
    gone = weakref.ref(it)
    del it
    gc.collect()
    assert gone() is None  # the watchdog holds it weakly
    it2 = lrp.Interpreter(SPIN, clock=lrp.ManualClock(), block_timeout_ms=1000)
    it2.block_timeout_ms = None
    assert it2.block_timeout_ms is None


def test_a_block_that_swallows_the_interrupt_is_interrupted_again():
    """`except BaseException` in the block catches the first interrupt; the watchdog
    delivers it again after a further timeout, and again, until the block lets it out."""
    program = """
(var caught := [0])
(machine m (state s (running [
while True:
    try:
        while True:
            pass
    except BaseException:
        caught = caught + 1
        if caught == 3:
            raise])))
(spawn m s)
"""
    it = lrp.Interpreter(program, clock=lrp.ManualClock(), block_timeout_ms=30)
    stepping = threading.Thread(target=it.step, daemon=True)
    stepping.start()
    stepping.join(JOIN_S)
    assert not stepping.is_alive()
    assert len(interrupted(it)) == 1 and it.variables()["caught"] == 3


def test_an_interrupt_python_swallows_in_a_finalizer_is_delivered_again(monkeypatch):
    """The block timeout's interrupt lands in a finalizer running inside the block: Python
    swallows it there, and nothing reaches the process's unraisable hook (pytest fails a
    test on an "Exception ignored" report); the block goes on, and the watchdog delivers
    the interrupt again."""
    unraisable: list[object] = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)

    class Spinner:
        def __del__(self) -> None:
            while True:
                pass

    program = """
(machine m (state s (running [
spinner = Spinner()
del spinner
while True:
    pass])))
(spawn m s)
"""
    it = lrp.Interpreter(program, {"Spinner": Spinner}, clock=lrp.ManualClock(),
                         block_timeout_ms=30)
    stepping = threading.Thread(target=it.step, daemon=True)
    stepping.start()
    stepping.join(JOIN_S)
    assert not stepping.is_alive()
    assert len(interrupted(it)) == 1 and unraisable == []
