"""The one run loop: commands between steps, a published view, pacing, stopping."""

from __future__ import annotations

import threading
import time

import pytest

from lrp.runtime.backend import HeadlessBackend
from lrp.runtime.pacing import Pacing
from lrp.runtime.records import UpdateResult
from lrp.runtime.runner import PAUSED, RUNNING, STOPPED, Runner

WAIT_S = 60.0  # the most a test waits for a thread; it normally takes milliseconds

PROGRAM = """
(var count := [0])
(machine m
  (var n := [0])
  (state a (running [n = n + 1; count = count + 1; hold()]))
  (state b)
  (on go a -> b)
  (event go [n >= limit]))
(spawn m a)
"""


class Backend(HeadlessBackend):
    """A manual clock, and `hold` and `limit` for the program."""

    def __init__(self) -> None:
        super().__init__(manual=True)
        self.gate: threading.Event | None = None
        self.inside = threading.Event()
        self.limit = 10**9

    def hold(self) -> None:
        if self.gate is not None:
            self.inside.set()
            self.gate.wait(WAIT_S)

    def bindings(self) -> dict[str, object]:
        return {"hold": self.hold, "limit": self.limit}


def until(condition, what: str) -> None:
    deadline = time.monotonic() + WAIT_S
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.002)


@pytest.fixture
def runner():
    from lrp import parse

    made = Runner(Backend(), parse(PROGRAM), step_ms=10.0, pacing=Pacing())
    made.start()
    yield made
    made.stop()
    assert made.join(WAIT_S)


def test_it_steps_on_its_own_thread_and_publishes_a_view(runner):
    until(lambda: runner.view().steps > 20, "steps")
    view = runner.view()
    assert view.status == RUNNING and view.run is not None
    # while running, the interpreter's view may lag a few ms behind the last step
    assert view.run.active_states() == ["m/a"] and view.run.step <= view.steps
    runner.pause().result(WAIT_S)
    paused = runner.view()  # once paused it is exact
    assert paused.run.step == paused.steps == runner.interpreter.step_count


def test_pause_step_resume_are_applied_between_steps(runner):
    runner.pause().result(WAIT_S)
    paused = runner.view()
    assert paused.status == PAUSED
    time.sleep(0.05)
    assert runner.view().steps == paused.steps  # nothing steps while paused
    record = runner.step().result(WAIT_S)
    assert record.index == paused.run.step + 1 and runner.view().steps == paused.steps + 1
    runner.resume().result(WAIT_S)
    with pytest.raises(RuntimeError, match="paused"):
        runner.step().result(WAIT_S)
    until(lambda: runner.view().steps > paused.steps + 5, "steps after resuming")


def test_set_variable_and_its_errors_come_back_through_the_future(runner):
    runner.pause().result(WAIT_S)
    runner.set_variable("n", 1000, "m").result(WAIT_S)
    assert runner.view().run.instance("m").variables["n"] == 1000
    with pytest.raises(KeyError, match="no variable of instance 'm' 'nope'"):
        runner.set_variable("nope", 1, "m").result(WAIT_S)


def test_updates_go_through_the_queue_and_bump_the_program_version(runner):
    result = runner.update(PROGRAM.replace("(state b)", "(state b) (state c)")).result(WAIT_S)
    assert result.applied and not result.restarted and result.added == ("state m/c",)
    assert runner.view().run.program_version == 2
    broken = runner.update("(machine").result(WAIT_S)
    assert not broken.applied and runner.view().run.program_version == 2


def test_updates_from_several_threads_are_applied_in_order_each_with_its_result(runner):
    """Four threads submit 25 edits each at once; every edit adds a state of its own name
    (and so removes the one before it). The runner applies them in the order of their
    numbers, and each future holds its own edit's result."""
    threads, each = 4, 25
    start = threading.Barrier(threads)
    submitted: dict[int, str] = {}  # update number -> the state its text adds
    futures = []
    lock = threading.Lock()

    def submit(thread: int) -> None:
        start.wait(WAIT_S)
        for i in range(each):
            name = f"t{thread}_{i}"
            future = runner.update(PROGRAM.replace("(state b)", f"(state b) (state {name})"))
            with lock:
                submitted[future.number] = name
                futures.append(future)

    seen = runner.feed.last
    workers = [threading.Thread(target=submit, args=(t,)) for t in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(WAIT_S)
    results = {future.number: future.result(WAIT_S) for future in futures}
    assert sorted(results) == list(range(1, threads * each + 1))
    for number, result in results.items():
        assert result.applied and result.added == (f"state m/{submitted[number]}",)
        before = submitted.get(number - 1)
        assert result.removed == ((f"state m/{before}",) if before else ())
    applied = [event for event in runner.feed.since(seen)[0] if isinstance(event, UpdateResult)]
    assert [r.added for r in applied] == [results[n].added for n in sorted(results)]
    until(lambda: runner.view().last_update_number == threads * each, "the last view")
    last = submitted[threads * each]
    assert [s.name for s in runner.view().run.program.machines[0].states] == ["a", "b", last]


def test_every_command_is_answered_even_when_the_run_ends_meanwhile(runner):
    futures = []

    def hammer() -> None:
        for _ in range(200):
            futures.append(runner.set_delay(0.0))

    workers = [threading.Thread(target=hammer) for _ in range(3)]
    for worker in workers:
        worker.start()
    runner.stop()
    for worker in workers:
        worker.join(WAIT_S)
    assert runner.join(WAIT_S)
    for future in futures:  # each one ran, or failed because the run had ended
        error = future.exception(WAIT_S)  # TimeoutError if it was never answered
        assert error is None or "ended" in str(error)


def test_a_runner_without_a_program_waits_for_one_that_parses():
    empty = Runner(Backend(), None, pacing=Pacing())
    empty.start()
    try:
        assert empty.view().status == STOPPED
        assert not empty.update("(machine", "x.lrp").result(WAIT_S).applied
        assert empty.view().status == STOPPED and empty.interpreter is None
        with pytest.raises(RuntimeError, match="never parsed"):
            empty.restart().result(WAIT_S)
        started = empty.update(PROGRAM, "x.lrp").result(WAIT_S)
        assert started.applied and started.reason == "the program started"
        until(lambda: empty.view().steps > 3, "steps of the first good program")
        assert empty.view().status == RUNNING
    finally:
        empty.stop()
        assert empty.join(WAIT_S)
    assert empty.view().status == STOPPED
    with pytest.raises(RuntimeError, match="ended"):
        empty.pause().result(WAIT_S)


def test_the_view_and_commands_answer_while_a_step_is_stuck(runner):
    backend = runner.backend
    backend.gate = threading.Event()
    try:
        assert backend.inside.wait(WAIT_S)
        stuck = runner.view()
        assert stuck.status == RUNNING and runner.busy_for_s() is not None
        paused = runner.pause()  # queued: applied once the step ends
        assert not paused.done()
    finally:
        backend.gate.set()
    paused.result(WAIT_S)
    assert runner.view().status == PAUSED and runner.busy_for_s() is None


def test_a_new_delay_ends_a_long_wait_at_once():
    from lrp import parse

    slow = Runner(Backend(), parse(PROGRAM), pacing=Pacing(delay_ms=60_000))
    slow.start()
    try:
        until(lambda: slow.view().steps == 1, "the first step")
        slow.set_delay(0.0).result(WAIT_S)
        until(lambda: slow.view().steps > 10, "steps at the new delay")
        assert slow.view().delay_ms == 0.0
    finally:
        slow.stop()
        assert slow.join(WAIT_S)


def test_stop_conditions_and_hooks_run_on_the_loop():
    from lrp import parse

    seen: list[int] = []
    runner = Runner(Backend(), parse(PROGRAM), pacing=Pacing(),
                    should_stop=lambda r: "enough" if r.steps >= 5 else None,
                    between_steps=lambda r: seen.append(r.steps))
    assert runner.run() == "enough"
    assert seen == [1, 2, 3, 4, 5] and runner.view().stop_reason == "enough"
    assert runner.feed.last > 0  # the records of the start went to the feed


def test_a_live_update_runs_inside_around_update_and_only_it():
    from contextlib import contextmanager

    from lrp import parse

    inside = False
    seen: list[tuple[str, bool]] = []

    @contextmanager
    def around():
        nonlocal inside
        inside = True
        try:
            yield
        finally:
            inside = False

    def observe(event: object) -> None:
        kind = getattr(event, "kind", type(event).__name__)
        seen.append((str(kind), inside))

    runner = Runner(Backend(), parse(PROGRAM), pacing=Pacing(), observers=[observe],
                    around_update=around,
                    should_stop=lambda r: "enough" if r.steps >= 3 else None)
    done = runner.update(PROGRAM + "(machine extra (state e))\n(spawn extra e)\n")
    assert runner.run() == "enough"
    assert done.result(0).applied and runner.view().last_update_number == 1
    start = seen.index(("spawn", False))  # the program's own start: not an update
    assert ("spawn", True) in seen and ("enter", True) in seen
    assert all(not held for kind, held in seen[:start + 1])


def test_without_a_live_feed_the_observers_hear_everything_and_a_breakpoint_still_pauses():
    from lrp import parse
    from lrp.runtime.interpreter import Interpreter

    heard: list[str] = []

    def make(program, subscribers):
        return Interpreter(program, {"hold": lambda: None, "limit": 3}, Backend().clock,
                           subscribers=subscribers, breakpoints=["m/b"])

    runner = Runner(Backend(), parse(PROGRAM), pacing=Pacing(), make=make,
                    observers=[lambda event: heard.append(event.kind)], live_feed=False,
                    should_stop=lambda r: "enough" if r.steps >= 50 else None)
    runner.start()
    try:
        until(lambda: runner.view().status == PAUSED, "the breakpoint to pause the run")
        assert runner.interpreter is not None
        assert runner.interpreter.active_states() == ["m/b"] and runner.view().steps < 50
        assert "breakpoint" in heard and "enter" in heard
        assert runner.feed.last == 0  # nobody reads a feed: none was kept
    finally:
        runner.stop()
        assert runner.join(WAIT_S)


def test_a_free_run_counts_the_steps_it_took_and_not_one_cut_short():
    # `--speed max`: the loop is the interpreter's (`tick_until`), which counts the steps;
    # a step that raises (Ctrl-C in a block) ends the run and is not one the runner took.
    from lrp import parse

    class Stop(BaseException):
        pass

    backend = Backend()
    taken: list[int] = []

    def hold() -> None:
        taken.append(1)
        if len(taken) == 30:
            raise Stop

    backend.hold = hold  # type: ignore[method-assign]
    runner = Runner(backend, parse(PROGRAM), step_ms=10.0, pacing=Pacing())
    with pytest.raises(Stop):
        runner.run()
    assert runner.interpreter is not None
    assert runner.interpreter.step_count == 30  # the interpreter counts the step cut short
    assert runner.steps == 29 == runner.view().steps
    assert backend.clock.now() == 290.0  # the backend moved on after each step taken
