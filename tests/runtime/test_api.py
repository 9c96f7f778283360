"""The public API of section 6: snapshots, subscribers, inspection, and driving from threads."""

from __future__ import annotations

import json
import math
import threading
from pathlib import Path

import numpy as np
import pytest

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, only, steps

WAIT_S = 60.0  # the most a thread test waits for an event; it normally takes milliseconds
LINE_FOLLOWER = (Path(__file__).parents[2] / "examples" / "line_follower.lrp").read_text()


# -- construction and inspection -----------------------------------------------------------


def test_the_interpreter_takes_a_parsed_program_or_text(clock):
    program = lrp.parse("(machine m (state a)) (spawn m a)", filename="robot.lrp")
    assert lrp.Interpreter(program, clock=clock).active_states() == ["m/a"]
    assert lrp.Interpreter("(machine m (state a)) (spawn m a)", clock=clock).program == program


def test_active_states_use_paths_alternating_machine_and_state_names(make, robot):
    it = make(LINE_FOLLOWER, **robot.bindings())
    assert it.active_states() == ["follower/looking", "follower/looking/lookalgo/lookleft"]
    assert [i.path for i in it.instances()] == ["follower", "follower/looking/lookalgo"]
    assert it.variables("follower/looking/lookalgo") == {"time": 100}
    assert it.variables()["lightthresh"] == 128


def test_variables_returns_a_copy(make):
    it = make("(var a := [1]) (machine m (var b := [2]) (state s)) (spawn m s)")
    it.variables()["a"] = 99
    it.variables("m")["b"] = 99
    assert it.variables() == {"a": 1} and it.variables("m") == {"b": 2}


def test_set_variable_sets_a_global_or_with_instance_a_machine_variable(make):
    it = make("(var a := [1]) (machine m (var a := [2]) (state s)) (spawn m s)")
    it.set_variable("a", 10)
    it.set_variable("a", 20, instance="m")
    assert it.variables() == {"a": 10} and it.variables("m") == {"a": 20}
    with pytest.raises(KeyError, match="no variable of instance 'm' 'zz' \\(known: a\\)"):
        it.set_variable("zz", 1, instance="m")


def test_last_transition_is_the_name_or_source_arrow_target_with_the_actual_wildcard_source(make):
    it = make("""
        (var go := [False])
        (machine m (state a) (state b) (state w)
          (eps a -> b) (on [go] *-> w) (on [go] *-> a named))
        (spawn m a)""")
    it.step()
    assert it.last_transition("m") == "a->b"
    it.set_variable("go", True)
    it.step()
    assert it.last_transition("m") == "b->w"
    it.update("""
        (var go := [False])
        (machine m (state a) (state b) (state w)
          (eps a -> b) (on [go] *-> a named))
        (spawn m a)""")
    it.set_variable("go", True)
    it.step()
    assert it.last_transition("m") == "named"
    with pytest.raises(KeyError, match="no live instance 'x'"):
        it.last_transition("x")


def test_two_interpreters_share_nothing(clock):
    source = ("(var n := [0]) (machine m (var k := [[]]) (state a (running [n = n + 1])))"
              " (spawn m a)")
    first = lrp.Interpreter(source, clock=clock)
    second = lrp.Interpreter(source, clock=clock)
    steps(first, 3)
    first.variables("m")["k"].append(1)
    assert second.variables() == {"n": 0}
    assert second.variables("m") == {"k": []}


# -- snapshots -----------------------------------------------------------------------------


def test_snapshot_is_json_serialisable_whatever_the_variables_hold(make, robot):
    class Opaque:
        def __repr__(self) -> str:
            raise RuntimeError("no repr")

    it = make(LINE_FOLLOWER + """
        (var weird := [{(1, 2): {1, 2}, "arr": np.arange(3), "nan": math.nan, "obj": opaque,
                       "big": list(range(500)), "np": np.float64(1.5), "nested": [[[[[1]]]]]}])""",
              np=np, math=math, opaque=Opaque(), **robot.bindings())
    it.step()
    snapshot = it.snapshot()
    text = json.dumps(snapshot, allow_nan=False)
    weird = json.loads(text)["globals"]["weird"]
    assert weird["np"] == 1.5 and weird["nan"] == "nan"
    assert "no repr" not in text and "Opaque object" in weird["obj"]


def test_snapshot_shows_the_run_and_the_programs_structure(make, robot, clock):
    it = make(LINE_FOLLOWER, **robot.bindings())
    clock.advance(30)
    it.step()
    snapshot = it.snapshot()
    assert snapshot["time"] == 30.0 and snapshot["step"] == 1 and snapshot["paused"] is False
    assert snapshot["active_states"] == it.active_states()
    root = snapshot["instances"][0]
    assert (root["path"], root["state"], root["last_transition"]) == (
        "follower", "moving", "t-moving")
    assert root["variables"] == {"nobump": True}
    machines = {machine["path"]: machine for machine in snapshot["machines"]}
    assert set(machines) == {"follower", "follower/looking/lookalgo"}
    assert [s["name"] for s in machines["follower/looking/lookalgo"]["states"]] == [
        "lookleft", "returnleft", "lookright", "returnright"]
    assert snapshot["notifications"] == []


# -- subscribers ---------------------------------------------------------------------------


def test_subscribe_delivers_records_as_they_happen_and_unsubscribe_stops_them(make):
    received: list[object] = []
    it = make("(machine m (state a) (state b) (eps a -> b go) (eps b -> a)) (spawn m a)")
    unsubscribe = it.subscribe(received.append)
    it.step()
    assert [(r.kind, getattr(r, "name", None)) for r in received] == [
        ("exit", None), ("transition", "go"), ("enter", None)]
    assert [r.to_dict()["kind"] for r in received] == ["exit", "transition", "enter"]
    unsubscribe()
    unsubscribe()  # twice is harmless
    it.step()
    assert len(received) == 3


def test_a_failing_subscriber_is_reported_once_and_does_not_stop_the_program(make):
    def broken(record: object) -> None:
        raise ValueError("bug in the UI")

    it = make("(machine m (state a) (state b) (eps a -> b) (eps b -> a)) (spawn m a)")
    it.subscribe(broken)
    steps(it, 4)
    assert it.active_states() == ["m/a"]
    notification = only(it, Kind.SUBSCRIBER)
    assert "ValueError: bug in the UI" in notification.message


def test_tick_takes_the_step_that_step_takes_without_making_its_record():
    program = ("(var n := [0]) (machine m (state a (running [n = n + 1])) (state b)"
               " (ontime 20 a -> b go) (eps b -> a)) (spawn m a)")
    heard: tuple[list[object], list[object]] = ([], [])
    clocks = (lrp.ManualClock(), lrp.ManualClock())
    stepped, ticked = (lrp.Interpreter(program, clock=clock) for clock in clocks)
    stepped.subscribe(heard[0].append)
    ticked.subscribe(heard[1].append)
    records = []
    for _ in range(5):
        records.extend(stepped.step().records)
        assert ticked.tick() is None
        for clock in clocks:
            clock.advance(10)
    assert heard[0] == heard[1] == records != []
    assert ticked.step_count == stepped.step_count == 5
    assert ticked.variables() == stepped.variables() == {"n": 3}
    assert ticked.active_states() == stepped.active_states()


# -- pause, step, resume, run and stop -----------------------------------------------------


def test_pause_step_resume(make, clock):
    it = make("(var n := [0]) (machine m (state a (running [n = n + 1]))) (spawn m a)")
    it.pause()
    assert it.paused
    it.step()
    assert it.variables() == {"n": 1}
    it.resume()
    assert not it.paused
    it.step()
    assert it.variables() == {"n": 2}


def run_in_thread(it: lrp.Interpreter, **options: object) -> threading.Thread:
    thread = threading.Thread(target=it.run, kwargs=options, daemon=True)
    thread.start()
    return thread


class Ticker:
    """Bound as `tick`: the running block calls it once per step; tests wait on it."""

    def __init__(self) -> None:
        self.count = 0
        self._changed = threading.Condition()

    def __call__(self) -> None:
        with self._changed:
            self.count += 1
            self._changed.notify_all()

    def wait_for_more(self, more: int) -> None:
        """Block until `more` further steps have run (bounded by WAIT_S)."""
        with self._changed:
            target = self.count + more
            assert self._changed.wait_for(lambda: self.count >= target, WAIT_S), \
                "the run loop did not step"


TICKING = "(var n := [0]) (machine m (state a (running [n = n + 1; tick()]))) (spawn m a)"


def test_run_and_stop_from_another_thread(make, clock):
    ticker = Ticker()
    it = make(TICKING, tick=ticker)
    thread = run_in_thread(it, delay_ms=10)
    ticker.wait_for_more(20)
    it.stop()
    thread.join(WAIT_S)
    assert not thread.is_alive()
    assert it.step_count >= 20
    assert clock.now() >= 190.0  # the delay was spent on the ManualClock


def test_a_stop_that_comes_before_the_loop_starts_still_ends_it(make):
    it = make(TICKING, tick=Ticker())
    it.stop()
    thread = run_in_thread(it, delay_ms=10)
    thread.join(WAIT_S)
    assert not thread.is_alive()
    it.run(delay_ms=10, steps=2)  # the stop request was consumed
    assert it.step_count == 2


def test_a_second_concurrent_run_is_refused(make):
    ticker = Ticker()
    it = make(TICKING, tick=ticker)
    thread = run_in_thread(it, delay_ms=1)
    try:
        ticker.wait_for_more(1)
        with pytest.raises(RuntimeError, match="already looping"):
            it.run()
    finally:
        it.stop()
        thread.join(WAIT_S)
    assert not thread.is_alive()


def test_pause_step_and_resume_while_run_loops_in_a_thread(make):
    ticker = Ticker()
    it = make(TICKING, tick=ticker)
    thread = run_in_thread(it, delay_ms=5)
    try:
        ticker.wait_for_more(3)
        it.pause()
        settled = it.step_count
        threading.Event().wait(0.05)  # give the loop the chance to (wrongly) step
        assert it.step_count <= settled + 1  # at most the step that was already waiting
        settled = it.step_count
        threading.Event().wait(0.05)
        assert it.step_count == settled
        it.step()  # single-stepping from this thread while the loop is paused
        assert it.step_count == settled + 1
        it.resume()
        ticker.wait_for_more(3)
    finally:
        it.stop()
        thread.join(WAIT_S)
    assert not thread.is_alive()


def test_updates_from_another_thread_are_applied_between_steps(make):
    ticker = Ticker()
    it = make(TICKING, tick=ticker)
    thread = run_in_thread(it, delay_ms=1)
    try:
        for round_ in range(20):
            extra = f" (machine extra{round_} (state s))" if round_ % 2 else ""
            result = it.update(TICKING + extra)
            assert result.applied and not result.restarted
            for instance in it.instances():
                assert instance.state in it.program.machines[0].states
        ticker.wait_for_more(3)
    finally:
        it.stop()
        thread.join(WAIT_S)
    assert not thread.is_alive()
    assert it.notifications == []
    assert it.variables()["n"] == ticker.count


def test_restart_from_another_thread(make):
    ticker = Ticker()
    it = make(TICKING, tick=ticker)
    thread = run_in_thread(it, delay_ms=1)
    try:
        ticker.wait_for_more(5)
        it.restart()
        it.pause()
        assert it.variables()["n"] < ticker.count
        it.restart()
        assert it.variables()["n"] == 0
        it.resume()
        ticker.wait_for_more(2)
    finally:
        it.stop()
        thread.join(WAIT_S)


@pytest.mark.parametrize("call", ["step()", "tick()", "restart()", "update('')"])
def test_step_update_and_restart_refuse_to_run_inside_a_step(make, call):
    holder: list[lrp.Interpreter] = []
    it = make(f"(machine m (state a (running [it().{call}]))) (spawn m a)",
              it=lambda: holder[0])
    holder.append(it)
    it.step()
    assert it.active_states() == ["m/a"]
    message = only(it, Kind.EXCEPTION).message
    assert message.startswith(f"RuntimeError: {call.split('(')[0]}() cannot be called from inside")
    assert kinds(it) == [Kind.EXCEPTION]


def test_subscribers_given_to_the_constructor_see_the_start():
    seen: list[object] = []
    lrp.Interpreter("(machine m (state a (onentry [1 / 0]))) (spawn m a) (spawn m a)",
                    clock=lrp.ManualClock(), subscribers=[seen.append])
    kinds = [getattr(record, "kind", None) for record in seen]
    assert kinds[:2] == ["spawn", "enter"]
    assert "exception" in kinds and "duplicate-spawn" in kinds
