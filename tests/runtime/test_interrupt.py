"""Interpreter.interrupt(): a runaway block fails with an `interrupted` notification (E2)."""

from __future__ import annotations

import gc
import os
import sys
import threading

import pytest

import lrp
from lrp.runtime.interrupts import BlockInterrupted

# each test twice: with the steps compiled, and interpreted (conftest.py)
pytestmark = pytest.mark.usefixtures("tier")

SPIN = """
(var count := [0])
(machine spinner
  (state spinning (running [
count = count + 1
while True:
    pass]))
  (on go spinning -> done t-done)
  (event go [count >= 2])
  (state done))
(spawn spinner spinning)
"""

RECURSION = """
(machine deep
  (state diving (running [
def down(n):
    if n < 400:
        return down(n + 1)
    bottom.set()
    while True:
        pass
down(0)]))
  (state done))
(spawn deep diving)
"""


def wait_for_block(it: lrp.Interpreter, thread: threading.Thread) -> None:
    """Wait until the interpreter's thread is inside a block (without any time limit that a
    slow machine could hit: the thread is alive until the block is interrupted)."""
    while it.running_block() is None:
        assert thread.is_alive(), "the step ended without running the block"
        threading.Event().wait(0.001)


def step_in_thread(it: lrp.Interpreter, results: list[lrp.StepRecord]) -> threading.Thread:
    thread = threading.Thread(target=lambda: results.append(it.step()), daemon=True)
    thread.start()
    return thread


def interrupted(it: lrp.Interpreter) -> list[lrp.Notification]:
    return [n for n in it.notifications if n.kind == "interrupted"]


def test_interrupt_stops_while_true_pass_and_the_program_goes_on():
    it = lrp.Interpreter(SPIN, clock=lrp.ManualClock())
    for expected in (1, 2):
        results: list[lrp.StepRecord] = []
        thread = step_in_thread(it, results)
        wait_for_block(it, thread)
        running = it.running_block()
        assert running is not None and running.where == "running of state 'spinning'"
        assert it.interrupt() is not None
        thread.join(30)
        assert not thread.is_alive()
        assert it.variables()["count"] == expected
        notes = interrupted(it)
        assert len(notes) == expected  # reported every time: each answers a request
        note = notes[-1]
        assert note.path == "spinner" and note.line in (6, 7)  # inside the loop
        assert "running of state 'spinning'" in note.message
        assert results[0].records[-1] == note
    assert it.running_block() is None
    assert it.interrupt() is None  # nothing runs between steps
    record = it.step()  # count >= 2: the program went on and the event fires
    assert [r.name for r in record.fired] == ["t-done"]


def test_interrupt_stops_a_deep_recursion_at_its_innermost_line():
    bottom = threading.Event()
    it = lrp.Interpreter(RECURSION, {"bottom": bottom}, clock=lrp.ManualClock())
    results: list[lrp.StepRecord] = []
    thread = step_in_thread(it, results)
    while not bottom.wait(0.01):
        assert thread.is_alive()
    assert it.interrupt() is not None
    thread.join(30)
    assert not thread.is_alive()
    (note,) = interrupted(it)
    assert note.path == "deep"
    assert note.line in (8, 9)  # the loop 400 frames down, not the block's first line
    assert it.active_states() == ["deep/diving"]


def test_interrupt_reason_is_in_the_message():
    it = lrp.Interpreter(SPIN, clock=lrp.ManualClock())
    results: list[lrp.StepRecord] = []
    thread = step_in_thread(it, results)
    wait_for_block(it, thread)
    it.interrupt("stop button")
    thread.join(30)
    assert "stop button" in interrupted(it)[0].message


def test_a_block_catching_exception_does_not_swallow_the_interrupt():
    program = """
(var tries := [0])
(machine m (state s (running [
while True:
    try:
        tries = tries + 1
    except Exception:
        pass])))
(spawn m s)
"""
    it = lrp.Interpreter(program, clock=lrp.ManualClock())
    results: list[lrp.StepRecord] = []
    thread = step_in_thread(it, results)
    wait_for_block(it, thread)
    it.interrupt()
    thread.join(30)
    assert not thread.is_alive() and len(interrupted(it)) == 1


def test_interrupts_fired_at_random_never_escape_a_block():
    """Hammer interrupt() from another thread while many short blocks run: no exception
    ever surfaces outside a block, and every interrupt that hit is reported exactly once."""
    program = """
(var n := [0])
(machine m
  (state s (onentry [n = n + 1]) (running [
n = n + 1
for _ in range(n % 300):
    pass]))
  (on e s -> s)
  (event e [n % 7 == 0]))
(spawn m s)
"""
    it = lrp.Interpreter(program, clock=lrp.ManualClock())
    # counted as they happen: `it.notifications` keeps only the last 1000
    reported: list[object] = []
    it.subscribe(lambda r: reported.append(r)
                 if isinstance(r, lrp.Notification) and r.kind == "interrupted" else None)
    hits: list[object] = []
    done = threading.Event()

    def hammer() -> None:
        while not done.is_set():
            if it.interrupt() is not None:
                hits.append(1)

    thread = threading.Thread(target=hammer, daemon=True)
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads as often as possible: many interleavings
    # No garbage collection meanwhile: an interrupt landing in a gc callback that runs
    # inside the block (hypothesis registers one) is swallowed by Python as "Exception
    # ignored", a limit documented in docs/debugging.md, not a race of ours.
    gc.disable()
    thread.start()
    try:
        for _ in range(3000):
            it.step()  # a BlockInterrupted escaping would fail the test here
    except BlockInterrupted:  # pragma: no cover - the failure this test is for
        pytest.fail("an interrupt escaped a block")
    finally:
        done.set()
        thread.join(30)
        sys.setswitchinterval(interval)
        gc.enable()
    assert len(reported) == len(hits)
    # the interpreter is still healthy: a further step runs its block
    before = it.variables()["n"]
    it.step()
    assert it.variables()["n"] >= before


# -- interrupts that Python swallows --------------------------------------------------------

SWALLOWED = """
(machine m (state s (running [
spin_in_python()
after.set()
while True:
    pass])))
(spawn m s)
"""


class Swallowing:
    """Runs, inside the block, code in which Python itself swallows an exception raised
    there (reports it to `sys.unraisablehook` instead): a finalizer, or a gc callback,
    that spins until the interrupt lands in it."""

    def __init__(self, where: str) -> None:
        self.where = where
        self.inside = threading.Event()
        self.thread = 0

    def __call__(self) -> None:
        self.thread = threading.get_ident()
        if self.where == "finalizer":
            spinner = self.Spinner(self.inside)
            del spinner  # its __del__ runs here, inside the block
        else:
            gc.callbacks.append(self.callback)
            try:
                gc.collect()  # the callback runs here, inside the block
            finally:
                gc.callbacks.remove(self.callback)

    def callback(self, phase: str, info: object) -> None:
        if phase == "stop" and threading.get_ident() == self.thread:
            self.spin()

    def spin(self) -> None:
        self.inside.set()
        while True:
            pass

    class Spinner:
        def __init__(self, inside: threading.Event) -> None:
            self.inside = inside

        def __del__(self) -> None:
            self.inside.set()
            while True:
                pass


@pytest.mark.parametrize("where", ["finalizer", "gc callback"])
def test_an_interrupt_python_swallows_in_the_block_is_delivered_again(where, monkeypatch):
    """The interrupt lands in a finalizer or a gc callback running inside the block: Python
    swallows it there (an "Exception ignored" report, which must not reach the process's
    unraisable hook: pytest fails a test on one), the block goes on, and the next
    interrupt() reaches it."""
    unraisable: list[object] = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)
    swallowing, after = Swallowing(where), threading.Event()
    it = lrp.Interpreter(SWALLOWED, {"spin_in_python": swallowing, "after": after},
                         clock=lrp.ManualClock())
    results: list[lrp.StepRecord] = []
    thread = step_in_thread(it, results)
    while not swallowing.inside.wait(0.01):
        assert thread.is_alive(), "the step ended without running the block"
    assert it.interrupt() is not None  # lands in the finalizer or callback: swallowed
    while not after.wait(0.01):
        assert thread.is_alive()
    assert it.interrupt() is not None  # the block goes on in its loop: delivered again
    thread.join(30)
    assert not thread.is_alive()
    assert len(interrupted(it)) == 1 and results[0].records[-1].kind == "interrupted"
    assert unraisable == []
    assert it.interrupt() is None  # nothing runs between steps


def test_a_second_interrupt_waits_while_the_first_has_not_been_raised():
    """An interrupt on its way (delivered, not yet raised: the block is inside C) is not
    delivered twice; once it is raised it ends the block as usual."""
    release = threading.Event()
    program = """
(machine m (state s (running [
release.wait()
while True:
    pass])))
(spawn m s)
"""
    it = lrp.Interpreter(program, {"release": release}, clock=lrp.ManualClock())
    results: list[lrp.StepRecord] = []
    thread = step_in_thread(it, results)
    wait_for_block(it, thread)
    assert it.interrupt() is not None
    assert it.interrupt() is None  # on its way: raised when the wait returns to Python
    release.set()
    thread.join(30)
    assert not thread.is_alive() and len(interrupted(it)) == 1


def test_an_interrupt_that_strikes_after_a_compiled_block_failed_never_escapes_the_step():
    """A reading block fails with an ordinary exception raised inside C (a write to a full
    pipe whose reader goes away) while an interrupt delivered during the block has not
    struck yet: it strikes at the first call the compiled step makes after the block (no
    bytecode in between is a point where it can). The step closes the window before any
    call and settles the interrupt, so it never escapes the step: the block is reported
    once, as failed (or as interrupted, when the interrupter got in before the block
    entered C)."""
    lock = threading.Lock()
    lock.acquire()
    reader, writer = os.pipe()
    os.set_blocking(writer, False)
    for size in (65536, 4096, 1):  # fill the pipe: a write of one byte waits
        try:
            while True:
                os.write(writer, b"x" * size)
        except BlockingIOError:
            pass
    os.set_blocking(writer, True)
    program = """
(machine m
  (state s)
  (event got [lock.release() or write(pipe, b'x')])
  (on got s -> t)
  (state t))
(spawn m s)
"""
    it = lrp.Interpreter(program, {"lock": lock, "write": os.write, "pipe": writer},
                         clock=lrp.ManualClock())

    def interrupter() -> None:
        lock.acquire()  # released by the block, which then waits inside the write
        assert it.interrupt() is not None
        os.close(reader)  # the waiting write fails (in C: nothing can strike before)

    thread = threading.Thread(target=interrupter, daemon=True)
    thread.start()
    try:
        it.step()
    finally:
        thread.join(30)
        os.close(writer)
    reported = [n for n in it.notifications if n.kind in ("exception", "interrupted")]
    assert len(reported) == 1 and reported[0].line == 4
    assert reported[0].kind == "interrupted" or "BrokenPipeError" in reported[0].message
    assert it.interrupt() is None and it.active_states() == ["m/s"]
    for _ in range(1000):  # nothing is left to strike later
        len(())


def test_an_interrupt_that_strikes_as_a_window_closes_is_that_block_s_and_the_step_goes_on():
    """An interrupt delivered as a reading block ends strikes at the first call after its
    window closed (`BlockGuard.settle`, called because an interrupter is looking): it is
    that block's, reported once at its line, and the rest of the step runs as before."""
    program = """
(machine m
  (state s (running [log.append('running')]))
  (event first [look() or False])
  (event second [log.append('second') or False])
  (on first s -> t) (on second s -> t)
  (state t))
(spawn m s)
"""
    log: list[str] = []
    armed = [True]

    def look() -> bool:  # an interrupter looks now, and its interrupt strikes at `settle`
        if armed[0]:
            armed[0] = False
            guard.pending = True

            def strike() -> bool:
                del guard.settle  # the real one from now on
                raise BlockInterrupted()

            guard.settle = strike  # type: ignore[method-assign]
        return False

    it = lrp.Interpreter(program, {"log": log, "look": look}, clock=lrp.ManualClock())
    guard = it._evaluator.guard  # type: ignore[attr-defined]
    it.step()
    assert [(n.kind, n.line) for n in it.notifications] == [("interrupted", 4)]
    assert log == ["second", "running"] and not guard.pending and guard.window is None
    it.step()
    assert log[2:] == ["second", "running"] and len(it.notifications) == 1
    assert it.active_states() == ["m/s"]
