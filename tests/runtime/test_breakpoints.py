"""it.breakpoints: states, transitions and notifications pause the run at the step's end."""

from __future__ import annotations

import pytest

import lrp
from lrp.runtime.breakpoints import Breakpoint

PROGRAM = """
(var ticks := [0])
(machine walker
  (state a (running [ticks = ticks + 1]))
  (state b
    (machine inner
      (state x)
      (state y)
      (ontime 20 x -> y t-xy))
    (onentry (spawn inner x)))
  (ontime 30 a -> b t-ab)
  (ontime 50 b -> a))
(machine other (state s (running [ticks = ticks + 100])))
(spawn walker a)
(spawn other s)
"""


def make() -> tuple[lrp.Interpreter, lrp.ManualClock]:
    clock = lrp.ManualClock()
    it = lrp.Interpreter(PROGRAM, clock=clock)
    return it, clock


def run_until_paused(
    it: lrp.Interpreter, clock: lrp.ManualClock, limit: int = 100
) -> lrp.StepRecord:
    for _ in range(limit):
        record = it.step()
        if it.paused:
            return record
        clock.advance(10)
    raise AssertionError("no breakpoint was hit")


def breakpoint_records(record: lrp.StepRecord) -> list[lrp.Record]:
    return [r for r in record.records if isinstance(r, lrp.Record) and r.kind == "breakpoint"]


def test_a_state_breakpoint_by_machine_and_state_pauses_at_the_end_of_the_step():
    it, clock = make()
    seen: list[object] = []
    it.subscribe(seen.append)
    it.breakpoints.add("walker/b")
    record = run_until_paused(it, clock)
    (hit,) = breakpoint_records(record)
    assert hit.name == "walker/b" and hit.path == "walker" and hit.step == record.index
    assert hit.message == "entered walker/b" and hit.time == it.time()
    assert record.records[-1] == hit  # after everything else of that step
    assert it.active_states() == ["walker/b", "walker/b/inner/x", "other/s"]
    assert it.variables()["ticks"] % 100 == 3  # `other` still ran in the step that hit
    assert hit in seen
    assert hit.to_dict()["kind"] == "breakpoint" and hit.to_dict()["step"] == record.index
    before = it.time()
    clock.advance(1000)
    assert it.time() == before  # paused: time stands still
    it.resume()
    clock.advance(10)
    assert not it.step().records or not it.paused


def test_a_state_breakpoint_by_instance_path_of_a_nested_machine():
    it, clock = make()
    it.breakpoints.add("walker/b/inner/y")
    record = run_until_paused(it, clock)
    (hit,) = breakpoint_records(record)
    assert hit.path == "walker/b/inner" and hit.message == "entered walker/b/inner/y"
    assert "walker/b/inner/y" in it.active_states()


def test_machine_state_form_matches_a_nested_instance_too():
    it, clock = make()
    it.breakpoints.add("inner/y")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "inner/y" and hit.path == "walker/b/inner"


def test_a_transition_breakpoint_by_name_and_by_source_target():
    it, clock = make()
    it.breakpoints.add("t-ab")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "t-ab" and hit.message == "transition t-ab (a->b) in walker"
    it.breakpoints.remove("t-ab")
    it.breakpoints.add("b->a")  # unnamed: its label is b->a
    it.resume()
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "b->a" and it.active_states()[0] == "walker/a"


def test_a_notification_breakpoint_by_kind():
    it = lrp.Interpreter("(machine m (state s (running [undefined_name]))) (spawn m s)",
                         clock=lrp.ManualClock())
    it.breakpoints.add("notification:unknown-name")
    record = it.step()
    (hit,) = breakpoint_records(record)
    assert hit.name == "notification:unknown-name" and hit.path == "m"
    assert "undefined_name" in (hit.message or "")
    assert it.paused


def test_step_while_paused_goes_on_and_stops_again_at_the_next_hit():
    it, clock = make()
    it.breakpoints.add("walker/a")
    it.breakpoints.add("walker/b")
    run_until_paused(it, clock)  # entered b
    taken = 0
    while True:
        record = it.step()  # each paused step lets one step period pass
        taken += 1
        if breakpoint_records(record):
            break
    assert it.paused and it.active_states()[0] == "walker/a" and taken == 5


def test_two_breakpoints_hit_in_one_step_give_two_records_and_one_pause():
    it, clock = make()
    it.breakpoints.add("t-ab")
    it.breakpoints.add("walker/b")
    names = [r.name for r in breakpoint_records(run_until_paused(it, clock))]
    assert names == ["t-ab", "walker/b"]


def test_unknown_targets_are_refused_with_a_suggestion():
    it, _ = make()
    suggestion = r"breakpoint walker/bb: machine 'walker' has no state 'bb' \(did you mean 'b'\?\)"
    with pytest.raises(ValueError, match=suggestion):
        it.breakpoints.add("walker/bb")
    with pytest.raises(ValueError, match="no transition named 't-abc'"):
        it.breakpoints.add("t-abc")
    with pytest.raises(ValueError, match="no transition a->x"):
        it.breakpoints.add("a->x")
    with pytest.raises(ValueError, match="no notification kind 'exceptoin'"):
        it.breakpoints.add("notification:exceptoin")
    with pytest.raises(ValueError, match="not a state path"):
        it.breakpoints.add("walker/b/inner")
    with pytest.raises(KeyError, match="no breakpoint walker/a"):
        it.breakpoints.remove("walker/a")
    assert len(it.breakpoints) == 0


def test_the_collection_api():
    it, _ = make()
    a = it.breakpoints.on_state("walker/a")
    b = it.breakpoints.on_transition("a->b")
    c = it.breakpoints.on_notification("exception")
    it.breakpoints.add("walker/a")  # twice is once
    assert list(it.breakpoints) == [a, b, c] and "walker/a" in it.breakpoints
    assert [str(x) for x in it.breakpoints] == ["walker/a", "a->b", "notification:exception"]
    assert b == Breakpoint("transition", "a->b")
    it.breakpoints.clear()
    assert len(it.breakpoints) == 0


def test_breakpoints_survive_an_update_that_keeps_their_target_and_are_dropped_otherwise():
    it, clock = make()
    it.breakpoints.add("walker/b")
    it.breakpoints.add("t-ab")
    it.breakpoints.add("notification:exception")
    edited = PROGRAM.replace("(ontime 30 a -> b t-ab)", "(ontime 40 a -> b t-go)")
    result = it.update(edited)
    assert result.applied
    assert [str(b) for b in it.breakpoints] == ["walker/b", "notification:exception"]
    (dropped,) = [n for n in it.notifications if n.kind == "breakpoint-dropped"]
    assert dropped.message.startswith("breakpoint t-ab dropped: no transition named 't-ab'")
    assert dropped.severity == "warning"
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "walker/b"


def test_a_star_source_breakpoint_is_hit_by_any_transition_into_its_target():
    text = """
(var n := [0])
(machine m
  (state a (running [n = n + 1])) (state b (running [n = n + 1]))
  (event back [n % 5 == 0])
  (ontime 20 a -> b)
  (on back *-> a))
(spawn m a)
"""
    clock = lrp.ManualClock()
    it = lrp.Interpreter(text, clock=clock)
    it.breakpoints.add("*->a")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "*->a" and hit.message == "transition a->a (a->a) in m"
    with pytest.raises(ValueError, match="no transition \\*->c"):
        it.breakpoints.add("*->c")
