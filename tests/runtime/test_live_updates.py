"""Live program updates, rules U1-U5 (and U6's sizes, functionally: the timing is a benchmark)."""

from __future__ import annotations

import json
from pathlib import Path

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, steps

LINE_FOLLOWER = (Path(__file__).parents[2] / "examples" / "line_follower.lrp").read_text()

TWO_STATES = """
(var g := [0])
(machine m (var n := [0])
  (state a (running [n = n + 1]) (onexit [log.append("exit a")]))
  (state b)
  (on [go] a -> b))
(var go := [False])
(spawn m a)
"""


def edit(source: str, old: str, new: str) -> str:
    assert old in source, old
    return source.replace(old, new, 1)


# -- U1 ------------------------------------------------------------------------------------


def test_U1_a_syntax_error_changes_nothing_and_the_result_carries_the_error(make):
    log: list[str] = []
    it = make(TWO_STATES, log=log)
    steps(it, 2)
    before = it.program
    result = it.update(TWO_STATES + "(machine broken")
    assert (result.applied, result.restarted) == (False, False)
    assert isinstance(result.error, lrp.LRPSyntaxError)
    assert result.error.line == 9
    assert (result.added, result.removed, result.changed) == ((), (), ())
    assert it.program is before
    it.step()
    assert it.variables("m") == {"n": 3}
    assert "update not applied" in result.summary()


def test_U1_the_next_good_text_is_compared_with_the_last_good_program(make):
    it = make(TWO_STATES, log=[])
    it.update("(machine")
    result = it.update(edit(TWO_STATES, "(state b)", "(state b) (state c)"))
    assert result.applied and not result.restarted
    assert result.added == ("state m/c",)


# -- U2 ------------------------------------------------------------------------------------


def test_U2_whitespace_and_comments_outside_blocks_are_not_changes(make):
    it = make(TWO_STATES, log=[])
    relaid = "; a comment\n" + TWO_STATES.replace("\n", "\n\n   ").replace("(state b)",
                                                                          "(state b) ; b")
    result = it.update(relaid)
    assert result.applied and not result.restarted
    assert (result.added, result.removed, result.changed) == ((), (), ())
    assert "no change" in result.summary()


def test_U2_elements_are_named_by_kind_and_stable_key(make, robot):
    it = make(LINE_FOLLOWER, **robot.bindings())
    new = edit(LINE_FOLLOWER, "(var time := [maxlook])", "(var time := [maxlook * 2])")
    new = edit(new, "(on outofline moving -> looking t-looking)",
               "(on outofline moving -> looking t-look)")
    new = edit(new, "(running [motors.forward(step)])", "(running [motors.forward(step * 2)])")
    new = edit(new, "(spawn follower looking)", "(spawn follower moving)")
    result = it.update(new)
    assert not result.restarted
    assert result.added == ("transition follower (on outofline moving -> looking t-look)",)
    assert result.removed == ("transition follower (on outofline moving -> looking t-looking)",)
    assert result.changed == (
        "spawn follower", "state follower/moving", "var follower/looking/lookalgo:time",
    )


def test_U2_a_renamed_state_is_a_removal_plus_an_addition(make):
    it = make(TWO_STATES, log=[])
    result = it.update(TWO_STATES.replace("(state b)", "(state c)"))
    assert result.added == ("state m/c",)
    assert result.removed == ("state m/b",)
    assert not result.restarted


# -- U3 ------------------------------------------------------------------------------------


def test_U3_paper_restarts_the_program_when_an_active_state_is_removed(make):
    log: list[str] = []
    it = make(TWO_STATES, log=log, update_policy="paper")
    steps(it, 2)
    it.set_variable("g", 5)
    result = it.update(edit(TWO_STATES, "(state a (running [n = n + 1]) "
                            '(onexit [log.append("exit a")]))', "(state c)")
                       .replace("a -> b", "c -> b").replace("(spawn m a)", "(spawn m c)"))
    assert result.applied and result.restarted
    assert result.reason == "active state 'm/a' was removed"
    assert result.restarts == [("", "program", "active state 'm/a' was removed")]
    assert log == []  # discarded without exit actions
    assert it.active_states() == ["m/c"]
    assert it.variables() == {"g": 0, "go": False}


def test_U3_paper_restarts_the_program_when_the_onentry_of_an_active_state_changes(make):
    log: list[str] = []
    it = make(TWO_STATES, log=log, update_policy="paper")
    steps(it, 2)
    result = it.update(edit(TWO_STATES, "(state a", '(state a (onentry [log.append("new")])'))
    assert result.restarted
    assert result.reason == "the onentry of active state 'm/a' changed"
    assert log == ["new"]
    assert it.variables("m") == {"n": 0}


def test_U3_paper_restarts_the_program_when_the_machine_of_a_live_instance_is_removed(make):
    source = """
        (machine m (state s (machine inner (state i)) (onentry (spawn inner i))) (state t))
        (spawn m s)"""
    it = make(source, update_policy="paper")
    result = it.update(source.replace("(machine inner (state i))", ""))
    assert result.restarted
    # the spawn in the active state's onentry did not change; the machine it names is gone
    assert result.reason == "machine 'm/s/inner' of live instance 'm/s/inner' was removed"
    assert it.active_states() == ["m/s"]
    assert kinds(it) == [Kind.MISSING_MACHINE]


def test_U3_paper_restarts_when_the_onentry_of_an_active_nested_state_changes(make):
    source = """
        (machine m (state s (machine inner (state i) (state j)) (onentry (spawn inner i))))
        (spawn m s)"""
    it = make(source, update_policy="paper")
    result = it.update(source.replace("(state i)", "(state i (onentry [x = 1]))"))
    assert result.restarted
    assert result.reason == "the onentry of active state 'm/s/inner/i' changed"


def test_U3_hot_swaps_a_changed_running_block_of_an_active_state(make):
    log: list[str] = []
    it = make(TWO_STATES, log=log)
    steps(it, 2)
    result = it.update(edit(TWO_STATES, "[n = n + 1]", "[n = n + 10]"))
    assert result.applied and not result.restarted
    assert result.changed == ("state m/a",)
    it.step()
    assert it.variables("m") == {"n": 12}
    assert it.active_states() == ["m/a"]


def test_U3_hot_swaps_a_changed_onexit_block_of_an_active_state(make):
    log: list[str] = []
    it = make(TWO_STATES, log=log)
    result = it.update(edit(TWO_STATES, '[log.append("exit a")]', '[log.append("new exit")]'))
    assert not result.restarted
    it.set_variable("go", True)
    it.step()
    assert log == ["new exit"]


def test_U3_changes_to_inactive_states_continue(make):
    it = make(TWO_STATES, log=[])
    steps(it, 2)
    result = it.update(edit(TWO_STATES, "(state b)", "(state b (onentry [x = 1]))"))
    assert not result.restarted
    result = it.update(edit(TWO_STATES, "(state b)", "").replace("a -> b", "a -> a"))
    assert not result.restarted
    assert result.removed == ("state m/b", "transition m (on [go] a -> b)")
    assert it.variables("m") == {"n": 2}


def test_U3_continuing_keeps_active_states_variable_values_and_state_timers(make, clock):
    source = ("(var g := [0]) (machine m (state a (running [g = g + 1])) (state b)"
              " (ontime 500 a -> b)) (spawn m a)")
    it = make(source)
    clock.advance(300)
    steps(it, 3)
    result = it.update(source.replace("(state b)", "(state b) (state c)"))
    assert not result.restarted
    assert it.variables() == {"g": 3}
    clock.advance(200)
    it.step()
    assert it.active_states() == ["m/b"]


def test_U3_an_added_top_level_spawn_starts_its_root_at_once(make):
    source = "(machine m (state a)) (machine n (state x (onentry [log.append('n')]))) (spawn m a)"
    log: list[str] = []
    it = make(source, log=log)
    result = it.update(source + " (spawn n x)")
    assert not result.restarted
    assert result.added == ("spawn n",)
    assert it.active_states() == ["m/a", "n/x"]
    assert log == ["n"]


def test_U3_a_removed_top_level_spawn_stops_its_instance_running_exit_actions(make):
    log: list[str] = []
    source = """
        (machine m (state a))
        (machine n (state x (onexit [log.append("exit x")])
          (machine c (state y (onexit [log.append("exit y")]))) (onentry (spawn c y))))
        (spawn m a) (spawn n x)"""
    it = make(source, log=log)
    result = it.update(source.replace("(spawn n x)", ""))
    assert not result.restarted
    assert result.removed == ("spawn n",)
    assert it.active_states() == ["m/a"]
    assert log == ["exit y", "exit x"]


def test_U3_a_changed_start_state_only_matters_at_the_next_restart(make):
    source = "(machine m (state a) (state b)) (spawn m a)"
    it = make(source)
    result = it.update(source.replace("(spawn m a)", "(spawn m b)"))
    assert not result.restarted
    assert result.changed == ("spawn m",)
    assert it.active_states() == ["m/a"]
    it.restart()
    assert it.active_states() == ["m/b"]


def test_U3_a_top_level_spawn_that_could_not_start_starts_once_an_edit_allows_it(make):
    it = make("(machine m (state a)) (spawn m typo)")
    assert it.active_states() == []
    result = it.update("(machine m (state a)) (spawn m a)")
    assert not result.restarted
    assert it.active_states() == ["m/a"]
    it = make("(spawn later s)")
    it.update("(machine later (state s)) (spawn later s)")
    assert it.active_states() == ["later/s"]


def test_U3_removing_a_machine_without_live_instances_continues(make):
    source = "(machine m (state a)) (machine spare (state s)) (spawn m a)"
    it = make(source)
    result = it.update("(machine m (state a)) (spawn m a)")
    assert not result.restarted
    assert result.removed == ("machine spare", "state spare/s")


# -- U4 ------------------------------------------------------------------------------------


def test_U4_an_added_transition_takes_part_from_the_next_step(make):
    it = make(TWO_STATES, log=[])
    result = it.update(edit(TWO_STATES, "(state b)", "(state b) (eps a -> b)"))
    assert not result.restarted
    assert it.active_states() == ["m/a"]
    it.step()
    assert it.active_states() == ["m/b"]


def test_U4_a_removed_transition_no_longer_fires(make):
    it = make(TWO_STATES, log=[])
    it.update(edit(TWO_STATES, "(on [go] a -> b)", ""))
    it.set_variable("go", True)
    it.step()
    assert it.active_states() == ["m/a"]


def test_U4_added_and_removed_events_take_effect_at_once(make):
    source = "(machine m (state a) (state b) (on e a -> b)) (spawn m a)"
    it = make(source)
    it.step()
    assert kinds(it) == [Kind.MISSING_EVENT]
    with_event = source.replace("(on e", "(event e [True]) (on e")
    assert it.update(with_event).added == ("event m:e",)
    it.step()
    assert it.active_states() == ["m/b"]


def test_U4_a_changed_event_condition_is_used_from_the_next_step(make):
    source = "(machine m (state a) (state b) (event e [False]) (on e a -> b)) (spawn m a)"
    it = make(source)
    it.step()
    result = it.update(source.replace("[False]", "[True]"))
    assert result.changed == ("event m:e",)
    it.step()
    assert it.active_states() == ["m/b"]


def test_U4_new_variables_are_initialised_at_once_globals_once(make):
    log: list[str] = []
    source = """
        (machine left (state s (onentry (spawn w a))))
        (machine right (state s (onentry (spawn w a))))
        (machine w (state a))
        (spawn left s) (spawn right s)"""
    it = make(source, log=log)
    it.update("(var g := [log.append('g') or 1])" + source.replace(
        "(machine w (state a))", "(machine w (var v := [log.append('v') or g + 1]) (state a))"))
    assert log == ["g", "v", "v"]
    assert it.variables() == {"g": 1}
    assert it.variables("left/s/w") == it.variables("right/s/w") == {"v": 2}


def test_U4_a_changed_initialiser_reinitialises_the_var_in_every_live_instance_in_order(make):
    log: list[str] = []
    source = """
        (machine left (state s (onentry (spawn w a))))
        (machine right (state s (onentry (spawn w a))))
        (machine w (var x := [1]) (var y := [2]) (var z := [3]) (state a (running [x = x + 100])))
        (spawn left s) (spawn right s)"""
    it = make(source, log=log)
    it.step()
    new = source.replace("(var x := [1])", "(var x := [log.append('x') or 10])")
    new = new.replace("(var z := [3])", "(var z := [log.append('z') or 30])")
    result = it.update(new)
    assert result.changed == ("var w:x", "var w:z")
    assert log == ["x", "z", "x", "z"]
    assert it.variables("left/s/w") == it.variables("right/s/w") == {"x": 10, "y": 2, "z": 30}


def test_U4_variables_that_merely_use_a_changed_variable_are_not_reevaluated(make):
    source = "(var maxlook := [100]) (machine m (var time := [maxlook]) (state a)) (spawn m a)"
    it = make(source)
    it.update(source.replace("[100]", "[300]"))
    assert it.variables() == {"maxlook": 300}
    assert it.variables("m") == {"time": 100}


def test_U4_removed_variables_disappear(make):
    source = "(var a := [1]) (var b := [2]) (machine m (var c := [3]) (var d := [4]) (state s))" \
             " (spawn m s)"
    it = make(source)
    it.update(source.replace("(var b := [2])", "").replace("(var d := [4])", ""))
    assert it.variables() == {"a": 1}
    assert it.variables("m") == {"c": 3}


def test_U4_a_changed_block_is_used_from_its_next_execution(make):
    log: list[str] = []
    source = ("(machine m (state a (onentry [log.append('old entry')])) (state b) (eps a -> b)"
              " (eps b -> a)) (spawn m a)")
    it = make(source, log=log)
    it.step()  # now in b, so a's onentry may change without a restart
    assert not it.update(source.replace("old entry", "new entry")).restarted
    it.step()
    assert log == ["old entry", "new entry"]


def test_U4_problems_are_reported_again_after_the_program_changes(make):
    source = "(machine m (state a (running [1 / 0]))) (spawn m a)"
    it = make(source)
    steps(it, 3)
    assert kinds(it) == [Kind.EXCEPTION]
    it.update(source + " ; only a comment: no change")
    steps(it, 3)
    assert kinds(it) == [Kind.EXCEPTION]
    it.update(source.replace("(state a", "(state b) (state a"))
    steps(it, 3)
    assert kinds(it) == [Kind.EXCEPTION, Kind.EXCEPTION]


# -- U5 ------------------------------------------------------------------------------------


def test_U5_every_update_reports_what_it_did_to_subscribers_too(make):
    received: list[object] = []
    it = make(TWO_STATES, log=[], update_policy="paper")
    it.subscribe(received.append)
    result = it.update(edit(TWO_STATES, "(state b)", "(state b) (state c)"))
    assert received == [result]
    assert result.kind == "update"
    assert result.summary() == "update applied: +1 -0 ~0, continued"
    data = result.to_dict()
    json.dumps(data)
    assert data["added"] == ["state m/c"] and data["restarted"] is False
    restart = it.update(TWO_STATES.replace("(state a", "(state z").replace("a -> b", "z -> b"))
    assert restart.summary().endswith("restarted: active state 'm/a' was removed")
    assert restart.to_dict()["reason"] == "active state 'm/a' was removed"
    assert restart.to_dict()["restarts"] == [
        {"instance": "", "action": "program", "reason": "active state 'm/a' was removed"}]
    broken = it.update("(machine")
    assert broken.to_dict()["error"].startswith("<program>:1:")


def test_U5_a_restart_is_recorded_for_subscribers(make):
    records: list[object] = []
    it = make(TWO_STATES, log=[], update_policy="paper")
    it.subscribe(records.append)
    it.update(TWO_STATES.replace("(state a", "(state z").replace("a -> b", "z -> b"))
    restarts = [r for r in records if isinstance(r, lrp.Record) and r.kind == "restart"]
    assert [r.message for r in restarts] == ["active state 'm/a' was removed"]


# -- U6 (functional; timings are measured by bench/interpreter_bench.py) -------------------


def test_U6_a_2000_state_program_takes_an_edit_without_restarting(make):
    states = " ".join(f"(state s{i})" for i in range(2000))
    ring = " ".join(f"(eps s{i} -> s{(i + 1) % 2000})" for i in range(2000))
    source = f"(machine big {states} {ring}) (spawn big s0)"
    it = make(source)
    steps(it, 5)
    result = it.update(source.replace("(state s1999)", "(state s1999) (state extra)"))
    assert not result.restarted and result.added == ("state big/extra",)
    assert it.active_states() == ["big/s5"]


def test_U4_a_reinitialised_variable_sees_only_the_variables_declared_before_it(make):
    source = ("(var a := [1]) (var b := [2])"
              " (machine m (var x := [10]) (var y := [20]) (state s)) (spawn m s)")
    it = make(source)
    it.update(source.replace("(var a := [1])", "(var a := [b + 1])")
                    .replace("(var x := [10])", "(var x := [y + 1])"))
    assert it.variables() == {"a": None, "b": 2}  # R1: b is declared after a
    assert it.variables("m") == {"x": None, "y": 20}
    assert kinds(it) == [Kind.UNKNOWN_NAME, Kind.UNKNOWN_NAME]
    it.update(source.replace("(var b := [2])", "(var b := [a + 5])")
                    .replace("(var y := [20])", "(var y := [x + 5])"))
    assert it.variables() == {"a": 1, "b": 6}
    assert it.variables("m") == {"x": 10, "y": 15}
