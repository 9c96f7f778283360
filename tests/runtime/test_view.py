"""The published view: queries from other threads never wait for a running step."""

from __future__ import annotations

import json
import threading

import pytest

import lrp

WAIT_S = 60.0  # how long a thread test waits for something that normally takes milliseconds

PROGRAM = """
(var count := [0])
(machine m
  (var n := [0])
  (state a (running [n = n + 1; count = count + 1; hold()]))
  (state b)
  (on go a -> b)
  (event go [n > 99]))
(spawn m a)
"""


@pytest.fixture
def held():
    """A step held inside a running block until `release` is set."""
    inside = threading.Event()
    release = threading.Event()

    def hold() -> None:
        inside.set()
        release.wait(WAIT_S)

    return inside, release, hold


def test_queries_answer_from_the_last_view_while_a_step_is_stuck_in_a_block(clock, held):
    inside, release, hold = held
    holding: list[object] = []  # the block calls hold() once this holds something
    it = lrp.Interpreter(PROGRAM, {"hold": lambda: holding and hold()}, clock)
    it.step()
    assert it.view().step == 1  # between steps the view is exact (and is now published)
    holding.append(True)  # the next step blocks until released
    stepping = threading.Thread(target=it.step)
    stepping.start()
    assert inside.wait(WAIT_S)
    answers: dict[str, object] = {}

    def ask() -> None:
        answers["active"] = it.active_states()
        answers["globals"] = it.variables()
        answers["m"] = it.variables("m")
        answers["last"] = it.last_transition("m")
        answers["snapshot"] = it.snapshot(structure=False)
        answers["view"] = it.view()

    asking = threading.Thread(target=ask)
    asking.start()
    asking.join(WAIT_S)
    finished_while_held = not asking.is_alive()
    release.set()
    stepping.join(WAIT_S)
    assert finished_while_held, "a query waited for the running step"
    assert answers["active"] == ["m/a"]
    assert answers["globals"] == {"count": 1} and answers["m"] == {"n": 1}
    assert answers["last"] is None
    snapshot = answers["snapshot"]
    assert isinstance(snapshot, dict) and snapshot["step"] == 1 and "machines" not in snapshot
    json.dumps(snapshot, allow_nan=False)
    assert it.variables() == {"count": 2}  # the step is over: live again


def test_the_view_is_immutable_and_versioned(clock):
    it = lrp.Interpreter(PROGRAM, {"hold": lambda: None}, clock)
    first = it.view()
    assert first.program_version == 1 and first.step == 0
    it.step()
    view = it.view()
    assert view is not first and view.step == 1 and first.step == 0
    assert view.instance("m").variables == {"n": 1}
    with pytest.raises(TypeError):
        view.globals["count"] = 5  # type: ignore[index]
    it.update(PROGRAM.replace("n > 99", "n > 98"))
    assert it.view().program_version == 2
    it.update(PROGRAM.replace("n > 99", "n > 98"))  # no change, same version
    assert it.view().program_version == 2
    assert it.snapshot()["program_version"] == 2


def test_the_view_resolves_ontime_timers_of_the_active_state(clock):
    it = lrp.Interpreter(
        "(machine m (var t := [250]) (state a) (state b) (state c)"
        " (ontime t a -> b) (ontime 100 a -> c)) (spawn m a)", clock=clock)
    timers = it.view().instance("m").timers
    assert [(t.transition_id, t.label, t.total_ms) for t in timers] == [
        (0, "a->b", 250.0), (1, "a->c", 100.0)]
