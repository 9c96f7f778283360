"""Live updates under both policies: renames keep running, restarts stay local (`local`);
the whole program restarts (`paper`)."""

from __future__ import annotations

import pytest

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, steps

NESTED = """
(var g := [0])
(machine m (var n := [0])
  (state a
    (onentry [log.append("enter a")])
    (running [n = n + 1])
    (onexit [log.append("exit a")])
    (machine k (var c := [10])
      (state i (running [c = c + 1]) (onexit [log.append("exit i")]))
      (state j))
    (onentry (spawn k i)))
  (state b)
  (ontime 1000 a -> b t-ab))
(machine other (var o := [0]) (state x (running [o = o + 1])))
(spawn m a) (spawn other x)
"""


def started(make, clock, policy: str, source: str = NESTED, log: list[str] | None = None):
    it = make(source, log=log if log is not None else [], update_policy=policy)
    clock.advance(300)
    steps(it, 3)
    it.set_variable("g", 7)
    return it


# -- renames ---------------------------------------------------------------------------------


def test_a_renamed_active_state_continues_without_exit_or_entry_actions(make, clock):
    log: list[str] = []
    it = started(make, clock, "local", log=log)
    log.clear()
    result = it.update(NESTED.replace("(state a", "(state alpha"))
    assert result.renamed == [("state", "m/a", "m/alpha")]
    assert result.restarts == [] and not result.restarted
    assert log == []
    assert it.active_states() == ["m/alpha", "m/alpha/k/i", "other/x"]
    assert it.variables("m") == {"n": 3} and it.variables("m/alpha/k") == {"c": 13}
    assert it.variables() == {"g": 7}
    assert "renamed state m/a -> m/alpha" in result.summary()
    # the ontime still names `a`: it simply refers to a missing state (E1) until fixed
    clock.advance(700)
    it.step()
    assert it.active_states()[0] == "m/alpha"
    assert Kind.MISSING_STATE not in kinds(it)  # the source is gone: the transition is inert
    it.update(NESTED.replace("(state a", "(state alpha").replace("a -> b", "alpha -> b"))
    it.step()  # the timer was kept: 1000 ms have passed since the entry of `a`
    assert it.active_states()[0] == "m/b"
    assert it.last_transition("m") == "t-ab"


def test_a_renamed_active_state_restarts_the_program_under_paper(make, clock):
    log: list[str] = []
    it = started(make, clock, "paper", log=log)
    log.clear()
    result = it.update(NESTED.replace("(state a", "(state alpha"))
    assert result.renamed == []
    assert result.restarts == [("", "program", "active state 'm/a' was removed")]
    assert it.active_states() == ["other/x"]  # (spawn m a) now names a missing state
    assert it.variables() == {"g": 0}


def test_a_rename_typed_letter_by_letter_never_restarts(make, clock):
    it = started(make, clock, "local")
    entered = it.instance("m").entered_at
    name = "a"
    for letter in "pproaching":  # ten updates: a -> ap -> app -> ... -> approaching
        new_name = name + letter
        result = it.update(NESTED.replace("(state a", f"(state {new_name}"))
        assert result.restarts == [], result.summary()
        assert result.renamed == [("state", f"m/{name}", f"m/{new_name}")]
        name = new_name
    assert it.active_states() == ["m/approaching", "m/approaching/k/i", "other/x"]
    assert it.instance("m").entered_at == entered
    assert it.variables("m") == {"n": 3}


def test_a_renamed_machine_continues_under_its_new_path(make, clock):
    it = started(make, clock, "local")
    result = it.update(NESTED.replace("(machine m ", "(machine robot ")
                       .replace("(spawn m a)", "(spawn robot a)"))
    assert result.renamed == [("machine", "m", "robot")]
    assert result.restarts == []
    assert it.active_states() == ["robot/a", "robot/a/k/i", "other/x"]
    assert it.variables("robot") == {"n": 3}
    snapshot = it.snapshot()
    assert [i["path"] for i in snapshot["instances"]] == ["robot", "other"]
    assert snapshot["instances"][0]["children"][0]["path"] == "robot/a/k"


def test_a_rename_lists_the_renamed_element_not_everything_it_holds(make, clock):
    edited = NESTED.replace("(machine m ", "(machine robot ").replace("(spawn m a)",
                                                                      "(spawn robot a)")
    local = started(make, clock, "local").update(edited)
    assert (local.removed, local.added) == (("machine m", "spawn m"),
                                            ("machine robot", "spawn robot"))
    paper = started(make, clock, "paper").update(edited)  # no renames: every element moved
    assert "state robot/a/k/i" in paper.added and "var m/a/k:c" in paper.removed
    state = started(make, clock, "local").update(NESTED.replace("(state a", "(state alpha"))
    assert (state.removed, state.added) == (("state m/a",), ("state m/alpha",))


def test_a_renamed_nested_machine_with_its_spawn_continues(make, clock):
    it = started(make, clock, "local")
    result = it.update(NESTED.replace("(machine k", "(machine sweep")
                       .replace("(spawn k i)", "(spawn sweep i)"))
    assert result.renamed == [("machine", "m/a/k", "m/a/sweep")]
    assert result.restarts == []
    assert it.variables("m/a/sweep") == {"c": 13}


def test_a_renamed_variable_keeps_its_live_value(make, clock):
    it = started(make, clock, "local")
    new = NESTED.replace("(var n := [0])", "(var count := [0])").replace("n = n", "count = count")
    result = it.update(new)
    assert ("var", "m:n", "m:count") in result.renamed
    assert it.variables("m") == {"count": 3}
    paper = started(make, clock, "paper")
    paper.update(new)
    assert paper.variables("m") == {"count": 0}


def test_a_renamed_global_keeps_its_value(make, clock):
    it = started(make, clock, "local")
    result = it.update(NESTED.replace("(var g := [0])", "(var gain := [0])"))
    assert result.renamed == [("var", "g", "gain")]
    assert it.variables() == {"gain": 7}


def test_a_renamed_event_keeps_its_transitions_firing(make):
    source = "(machine m (state a) (state b) (event go [flag[0]]) (on go a -> b)) (spawn m a)"
    flag = [False]
    it = make(source, flag=flag)
    result = it.update(source.replace("go", "start"))
    assert result.renamed == [("event", "m:go", "m:start")]
    flag[0] = True
    it.step()
    assert it.active_states() == ["m/b"]


# -- local restarts -------------------------------------------------------------------------


def test_a_changed_onentry_re_enters_only_that_state(make, clock):
    log: list[str] = []
    it = started(make, clock, "local", log=log)
    log.clear()
    result = it.update(NESTED.replace('(onentry [log.append("enter a")])',
                                      '(onentry [log.append("new entry")])'))
    assert result.restarts == [("m", "reentered", "the onentry of active state 'm/a' changed")]
    assert log == ["exit i", "exit a", "new entry"]
    assert it.instance("m").entered_at == clock.now()  # the timer restarted
    assert it.variables("m") == {"n": 3}  # as a self-transition: the variables stay
    assert it.variables("m/a/k") == {"c": 10}  # the child was stopped and spawned again
    assert it.variables("other") == {"o": 3} and it.variables() == {"g": 7}


def test_a_changed_onentry_restarts_everything_under_paper(make, clock):
    log: list[str] = []
    it = started(make, clock, "paper", log=log)
    log.clear()
    result = it.update(NESTED.replace('[log.append("enter a")]', '[log.append("new entry")]'))
    assert result.restarts == [("", "program", "the onentry of active state 'm/a' changed")]
    assert log == ["new entry"]  # discarded without exit actions
    assert it.variables("other") == {"o": 0} and it.variables() == {"g": 0}


def test_an_owner_re_entered_by_the_same_edit_takes_its_child_along(make, clock):
    log: list[str] = []
    it = started(make, clock, "local", log=log)
    log.clear()
    state_i = '(state i (running [c = c + 1]) (onexit [log.append("exit i")]))'
    result = it.update(NESTED.replace(state_i, "(state i (running [c = c + 2]))"))
    assert result.restarts == []  # a changed running block is hot-swapped
    result = it.update(NESTED.replace(state_i, "").replace("(state j)", "(state i) (state j)"))
    assert result.restarts == []  # same name, new content: a change, not a removal
    removed = NESTED.replace(state_i, "").replace("(spawn k i)", "(spawn k j)")
    it.update(NESTED)
    it.set_variable("c", 99, instance="m/a/k")
    log.clear()
    # the state is removed and the owner's onentry names j: the owner is re-entered
    result = it.update(removed)
    assert result.restarts == [("m", "reentered", "the onentry of active state 'm/a' changed")]
    assert log == ["exit a", "enter a"]  # the child's state is gone: no exit of i
    assert it.active_states() == ["m/a", "m/a/k/j", "other/x"]
    assert it.variables("m/a/k") == {"c": 10}


def test_a_child_whose_active_state_is_removed_restarts_in_its_spawn_start_state(make, clock):
    log: list[str] = []
    source = NESTED.replace("(spawn k i)", "(spawn k j)")
    it = make(source, log=log)
    it.update(source.replace("(state j)", "(state j) (eps j -> i)"))
    it.step()  # the child goes to i
    assert it.active_states() == ["m/a", "m/a/k/i", "other/x"]
    it.set_variable("c", 99, instance="m/a/k")
    it.set_variable("n", 5, instance="m")
    log.clear()
    state_i = '(state i (running [c = c + 1]) (onexit [log.append("exit i")]))'
    result = it.update(source.replace(state_i, ""))
    assert result.restarts == [("m/a/k", "restarted", "active state 'm/a/k/i' was removed")]
    assert log == []  # no exit actions: the state's text is gone
    assert it.active_states() == ["m/a", "m/a/k/j", "other/x"]
    assert it.variables("m/a/k") == {"c": 10}  # initialised afresh
    assert it.variables("m") == {"n": 5}  # the owner goes on


def test_a_removed_active_state_whose_spawn_cannot_start_stops_the_instance(make, clock):
    log: list[str] = []
    it = started(make, clock, "local", log=log)
    log.clear()
    state_i = '(state i (running [c = c + 1]) (onexit [log.append("exit i")]))'
    result = it.update(NESTED.replace(state_i, "(state i2)"))
    assert result.restarts == [("m/a/k", "stopped", "active state 'm/a/k/i' was removed, and "
                                "its spawn names the unknown start state 'i'")]
    assert log == []
    assert it.active_states() == ["m/a", "other/x"]
    assert Kind.INSTANCE_STOPPED in kinds(it)
    assert "stopped m/a/k: active state 'm/a/k/i' was removed" in result.summary()


def test_a_removed_active_root_state_restarts_that_root_alone(make, clock):
    log: list[str] = []
    source = NESTED.replace("(state b)", "(state b (running [n = n + 100]))")
    it = started(make, clock, "local", source, log)
    log.clear()
    new = source.replace("(spawn m a)", "(spawn m b)")
    body_a = new[new.index("(state a\n"):new.index("(state b")]
    result = it.update(new.replace(body_a, ""))
    assert result.restarts == [("m", "restarted", "active state 'm/a' was removed")]
    assert log == []  # discarded without exit actions, children too
    assert it.active_states() == ["m/b", "other/x"]
    assert it.variables("m") == {"n": 0}  # initialised afresh
    assert it.variables("other") == {"o": 3} and it.variables() == {"g": 7}
    it.step()
    assert it.variables("m") == {"n": 100} and it.variables("other") == {"o": 4}


def test_a_removed_machine_of_a_live_instance_discards_only_that_instance(make, clock):
    log: list[str] = []
    it = started(make, clock, "local", log=log)
    log.clear()
    machine_k = NESTED[NESTED.index("(machine k"):NESTED.index("(onentry (spawn k i))")]
    result = it.update(NESTED.replace(machine_k, ""))
    assert result.restarts == [("m/a/k", "stopped",
                                "machine 'm/a/k' of live instance 'm/a/k' was removed")]
    assert log == []
    assert it.active_states() == ["m/a", "other/x"]
    assert it.variables("m") == {"n": 3}
    # its owner stays active; the spawn naming the missing machine reports when it runs
    it.update(NESTED.replace(machine_k, "").replace('[log.append("enter a")]', "[1]"))
    assert Kind.MISSING_MACHINE in kinds(it)


@pytest.mark.parametrize("policy", ["local", "paper"])
def test_updates_that_need_no_restart_behave_alike_under_both_policies(make, clock, policy):
    it = started(make, clock, policy)
    result = it.update(NESTED.replace("(state b)", "(state b) (state c)"))
    assert result.added == ("state m/c",) and not result.restarted
    assert it.active_states() == ["m/a", "m/a/k/i", "other/x"]
    assert it.variables("m") == {"n": 3}


def test_the_interpreter_refuses_an_unknown_policy():
    with pytest.raises(ValueError, match="update_policy must be one of 'local', 'paper'"):
        lrp.Interpreter("(machine m (state a))", update_policy="sometimes")


def test_local_is_the_default_policy():
    assert lrp.Interpreter("(machine m (state a))").update_policy == "local"
