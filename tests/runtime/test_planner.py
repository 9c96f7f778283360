"""The update planner on its own: `plan_update(old, new, live)` for each rule, no interpreter."""

from __future__ import annotations

import pytest

import lrp
from lrp.language.diff import Element
from lrp.runtime.planner import LiveInstance, plan_update

ROOT = LiveInstance("m", "m", "a")

TWO = """
(machine m (var n := [0])
  (state a (running [n = n + 1]) (onexit [x = 1]))
  (state b)
  (on [go] a -> b))
(spawn m a)
"""


def plan(old: str, new: str, *live: LiveInstance, policy: str = "local"):
    return plan_update(lrp.parse(old), lrp.parse(new), live or (ROOT,), policy)


def test_an_unknown_policy_is_refused():
    with pytest.raises(ValueError, match="update_policy must be one of local, paper"):
        plan(TWO, TWO, policy="global")


def test_no_change_plans_nothing():
    result = plan(TWO, TWO)
    assert result.changes.empty and not result.renamed and not result.restarts
    assert not result.start_roots


# -- renames -------------------------------------------------------------------------------


def test_a_state_renamed_with_its_content_is_a_rename_and_the_instance_moves():
    result = plan(TWO, TWO.replace("(state a", "(state c"))
    assert result.renamed == (("state", "m/a", "m/c"),)
    assert result.restarts == ()
    assert [(m.path, m.machine, m.state) for m in result.moves] == [("m", "m", "c")]


def test_a_state_renamed_with_its_transitions_is_one_rename():
    new = TWO.replace("(state a", "(state c").replace("a -> b", "c -> b")
    result = plan(TWO, new.replace("(spawn m a)", "(spawn m c)"))
    assert result.renamed == (("state", "m/a", "m/c"),)
    assert result.restarts == ()


def test_a_renamed_state_with_different_content_is_a_removal_and_the_instance_restarts():
    result = plan(TWO, TWO.replace("(state a (running [n = n + 1])", "(state c (running [n])"))
    assert result.renamed == ()
    assert [r.entry() for r in result.restarts] == [
        ("m", "stopped", "active state 'm/a' was removed, and its spawn names the unknown "
                         "start state 'a'")]


def test_two_renames_in_one_machine_are_no_rename():
    source = "(machine m (state a) (state b)) (spawn m a)"
    result = plan(source, "(machine m (state c) (state d)) (spawn m c)")
    assert result.renamed == ()
    assert [r.action for r in result.restarts] == ["restarted"]
    assert result.restarts[0].start is not None and result.restarts[0].start.state == "c"


def test_one_removed_and_two_added_with_the_same_content_is_no_rename():
    source = "(machine m (state a) (state z (running [1]))) (spawn m a)"
    result = plan(source, "(machine m (state c) (state d) (state z (running [1]))) (spawn m c)")
    assert result.renamed == ()
    assert [r.action for r in result.restarts] == ["restarted"]


def test_a_machine_renamed_with_its_spawn_moves_its_instances_and_stops_nothing():
    source = "(machine m (state a (machine k (state i)) (onentry (spawn k i)))) (spawn m a)"
    new = "(machine n (state a (machine k (state i)) (onentry (spawn k i)))) (spawn n a)"
    child = LiveInstance("m/a/k", "m/a/k", "i", "m")
    result = plan(source, new, ROOT, child)
    assert result.renamed == (("machine", "m", "n"),)
    assert result.restarts == () and result.stop_roots == ()
    assert [(m.path, m.machine, m.state) for m in result.moves] == [
        ("m", "n", "a"), ("m/a/k", "n/a/k", "i")]


def test_a_nested_machine_renamed_with_the_spawn_naming_it_does_not_change_the_state():
    source = "(machine m (state a (machine k (state i)) (onentry (spawn k i)))) (spawn m a)"
    new = source.replace("machine k", "machine q").replace("spawn k", "spawn q")
    child = LiveInstance("m/a/k", "m/a/k", "i", "m")
    result = plan(source, new, ROOT, child)
    assert result.renamed == (("machine", "m/a/k", "m/a/q"),)
    assert result.restarts == ()
    assert result.moves[1].machine == "m/a/q"


def test_a_state_renamed_inside_a_spawn_start_state_too_keeps_the_owner_unchanged():
    source = ("(machine m (state a (machine k (state i) (state j)) (onentry (spawn k i))))"
              " (spawn m a)")
    new = source.replace("(state i)", "(state i2)").replace("(spawn k i)", "(spawn k i2)")
    child = LiveInstance("m/a/k", "m/a/k", "i", "m")
    result = plan(source, new, ROOT, child)
    assert result.renamed == (("state", "m/a/k/i", "m/a/k/i2"),)
    assert result.restarts == ()


def test_a_variable_renamed_with_its_initialiser_is_carried_not_reinitialised():
    result = plan(TWO, TWO.replace("(var n :=", "(var count :=").replace("n = n", "count = count"))
    assert ("var", "m:n", "m:count") in result.renamed
    assert result.rename_variables == ((Element("var", "m", "count"), "n"),)
    assert result.init_variables == frozenset() and result.drop_variables == ()


def test_a_variable_renamed_and_given_a_new_initialiser_is_dropped_and_initialised():
    result = plan(TWO, TWO.replace("(var n := [0])", "(var count := [1])"))
    assert result.renamed == ()
    assert result.drop_variables == (Element("var", "m", "n"),)
    assert result.init_variables == frozenset({Element("var", "m", "count")})


def test_a_global_and_an_event_renamed():
    source = "(var g := [1]) (machine m (state a) (event e [True]) (on e a -> a)) (spawn m a)"
    new = "(var h := [1]) (machine m (state a) (event f [True]) (on f a -> a)) (spawn m a)"
    result = plan(source, new)
    assert set(result.renamed) == {("var", "g", "h"), ("event", "m:e", "m:f")}


def test_under_paper_nothing_is_a_rename():
    result = plan(TWO, TWO.replace("(state a", "(state c"), policy="paper")
    assert result.renamed == ()
    assert [r.entry() for r in result.restarts] == [
        ("", "program", "active state 'm/a' was removed")]


# -- local restarts -------------------------------------------------------------------------


def test_a_changed_onentry_of_an_active_state_re_enters_only_that_state():
    result = plan(TWO, TWO.replace("(state a", "(state a (onentry [x = 2])"))
    assert [r.entry() for r in result.restarts] == [
        ("m", "reentered", "the onentry of active state 'm/a' changed")]
    paper = plan(TWO, TWO.replace("(state a", "(state a (onentry [x = 2])"), policy="paper")
    assert [r.entry() for r in paper.restarts] == [
        ("", "program", "the onentry of active state 'm/a' changed")]


def test_a_removed_active_state_restarts_its_instance_in_the_spawn_start_state():
    source = "(machine m (state a) (state b)) (spawn m b)"
    result = plan(source, "(machine m (state b)) (spawn m b)")
    assert [(r.entry(), r.start.state if r.start else None) for r in result.restarts] == [
        (("m", "restarted", "active state 'm/a' was removed"), "b")]


def test_a_removed_active_state_of_a_child_restarts_it_by_its_owner_spawn():
    source = """(machine m (state a (machine k (state i) (state j)) (onentry (spawn k j))))
                (machine other (state o)) (spawn m a) (spawn other o)"""
    new = source.replace("(state i)", "")
    live = (ROOT, LiveInstance("m/a/k", "m/a/k", "i", "m"), LiveInstance("other", "other", "o"))
    result = plan(source, new, *live)
    assert [r.entry() for r in result.restarts] == [
        ("m/a/k", "restarted", "active state 'm/a/k/i' was removed")]
    assert result.restarts[0].start is not None and result.restarts[0].start.state == "j"


def test_a_removed_active_state_without_a_spawn_stops_the_instance():
    source = "(machine m (state a) (state b)) (spawn m a)"
    result = plan(source, "(machine m (state b))")
    assert [r.entry() for r in result.restarts] == [
        ("m", "stopped", "active state 'm/a' was removed, and no spawn in the program "
                         "starts it")]


def test_a_removed_machine_of_a_live_instance_stops_only_that_instance():
    source = "(machine m (state s (machine inner (state i)) (onentry (spawn inner i)))) (spawn m s)"
    live = (LiveInstance("m", "m", "s"), LiveInstance("m/s/inner", "m/s/inner", "i", "m"))
    result = plan(source, source.replace("(machine inner (state i))", ""), *live)
    assert [r.entry() for r in result.restarts] == [
        ("m/s/inner", "stopped", "machine 'm/s/inner' of live instance 'm/s/inner' was removed")]


def test_nothing_is_planned_below_an_instance_that_restarts():
    source = """(machine m (state a (machine k (state i)) (onentry (spawn k i))) (state b))
                (spawn m b)"""
    new = "(machine m (state b)) (spawn m b)"
    live = (LiveInstance("m", "m", "a"), LiveInstance("m/a/k", "m/a/k", "i", "m"))
    result = plan(source, new, *live)
    assert [r.entry()[:2] for r in result.restarts] == [("m", "restarted")]


def test_variables_and_roots_to_drop_initialise_stop_and_start():
    source = "(var g := [1]) (machine m (var v := [2]) (state a)) (machine n (state x))" \
             " (spawn m a) (spawn n x)"
    new = "(var h := [3]) (machine m (var v := [20]) (state a)) (machine n (state x))" \
          " (spawn m a)"
    result = plan(source, new, ROOT, LiveInstance("n", "n", "x"))
    assert result.drop_variables == (Element("var", "", "g"),)
    assert result.init_variables == frozenset({Element("var", "", "h"), Element("var", "m", "v")})
    assert result.stop_roots == ("n",)
    assert result.start_roots
