"""Breakpoints follow renames (update_policy "local"): states, machines, transitions and
events renamed by a live update move the breakpoints that name them; only a target that is
really gone drops its breakpoint, with a notification."""

from __future__ import annotations

import lrp

from .test_breakpoints import PROGRAM, breakpoint_records, run_until_paused

EVENTS = """
(var ticks := [0])
(machine m
  (event go [ticks > 2])
  (state a (running [ticks = ticks + 1]))
  (state b)
  (on go a -> b t-go))
(spawn m a)
"""


def start(text: str = PROGRAM, policy: str = "local",
          *breakpoints: str) -> tuple[lrp.Interpreter, lrp.ManualClock]:
    clock = lrp.ManualClock()
    it = lrp.Interpreter(text, clock=clock, update_policy=policy)
    for spec in breakpoints:
        it.breakpoints.add(spec)
    return it, clock


def shown(it: lrp.Interpreter) -> list[str]:
    return [str(b) for b in it.breakpoints]


def dropped(it: lrp.Interpreter) -> list[str]:
    return [n.message for n in it.notifications if n.kind == "breakpoint-dropped"]


def rename_a(text: str) -> str:
    return (text.replace("(state a ", "(state alpha ").replace("a -> b", "alpha -> b")
            .replace("b -> a", "b -> alpha").replace("(spawn walker a)", "(spawn walker alpha)"))


def test_a_renamed_state_moves_its_state_and_source_target_breakpoints():
    it, clock = start(PROGRAM, "local", "walker/a", "a->b", "b->a", "t-ab")
    result = it.update(rename_a(PROGRAM))
    assert ("state", "walker/a", "walker/alpha") in result.renamed
    assert shown(it) == ["walker/alpha", "alpha->b", "b->alpha", "t-ab"]
    assert dropped(it) == []
    it.breakpoints.remove("alpha->b")
    it.breakpoints.remove("t-ab")
    names = [r.name for r in breakpoint_records(run_until_paused(it, clock))]
    assert names == ["b->alpha", "walker/alpha"]  # a->b, then back from b to alpha


def test_a_renamed_state_moves_instance_paths_below_it():
    it, clock = start(PROGRAM, "local", "walker/b/inner/y", "inner/y", "walker/b")
    renamed = (PROGRAM.replace("(state b\n", "(state beta\n").replace("-> b t-ab", "-> beta t-ab")
               .replace("(ontime 50 b -> a)", "(ontime 50 beta -> a)"))
    result = it.update(renamed)
    assert ("state", "walker/b", "walker/beta") in result.renamed
    assert shown(it) == ["walker/beta/inner/y", "inner/y", "walker/beta"]
    it.breakpoints.remove("inner/y")
    it.breakpoints.remove("walker/beta")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "walker/beta/inner/y" and hit.path == "walker/beta/inner"
    assert dropped(it) == []


def test_a_renamed_machine_moves_machine_state_forms_and_instance_paths():
    it, clock = start(PROGRAM, "local", "inner/y", "walker/b/inner/y", "walker/a", "t-xy")
    result = it.update(PROGRAM.replace("(machine inner", "(machine core")
                       .replace("(spawn inner x)", "(spawn core x)"))
    assert ("machine", "walker/b/inner", "walker/b/core") in result.renamed
    assert shown(it) == ["core/y", "walker/b/core/y", "walker/a", "t-xy"]
    result = it.update(PROGRAM.replace("(machine inner", "(machine core")
                       .replace("(spawn inner x)", "(spawn core x)")
                       .replace("(machine walker", "(machine stroller")
                       .replace("(spawn walker a)", "(spawn stroller a)"))
    assert ("machine", "walker", "stroller") in result.renamed
    assert shown(it) == ["core/y", "stroller/b/core/y", "stroller/a", "t-xy"]
    assert dropped(it) == []
    it.breakpoints.clear()
    it.breakpoints.add("stroller/b/core/y")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.path == "stroller/b/core"


def test_a_renamed_transition_moves_its_breakpoint_also_with_its_states_renamed():
    it, clock = start(PROGRAM, "local", "t-ab", "t-xy")
    result = it.update(PROGRAM.replace("t-ab", "t-go"))
    assert result.applied and shown(it) == ["t-go", "t-xy"] and dropped(it) == []
    it.update(rename_a(PROGRAM).replace("t-ab", "t-start"))
    assert shown(it) == ["t-start", "t-xy"] and dropped(it) == []
    it.breakpoints.remove("t-xy")
    (hit,) = breakpoint_records(run_until_paused(it, clock))
    assert hit.name == "t-start" and hit.message == "transition t-start (alpha->b) in walker"


def test_a_renamed_event_keeps_its_transitions_breakpoints_and_moves_a_renamed_one():
    it, clock = start(EVENTS, "local", "t-go", "a->b")
    result = it.update(EVENTS.replace("(event go ", "(event begin ").replace("on go", "on begin"))
    assert ("event", "m:go", "m:begin") in result.renamed
    assert shown(it) == ["t-go", "a->b"]
    it.update(EVENTS.replace("(event go ", "(event begin ")
              .replace("(on go a -> b t-go)", "(on begin a -> b t-begin)"))
    assert shown(it) == ["t-begin", "a->b"] and dropped(it) == []
    names = [r.name for r in breakpoint_records(run_until_paused(it, clock))]
    assert names == ["t-begin", "a->b"]


def test_a_target_really_gone_is_dropped_with_a_notification():
    it, _ = start(PROGRAM, "local", "walker/a", "t-ab", "inner/y")
    it.update(PROGRAM.replace("(ontime 30 a -> b t-ab)", "(ontime 40 a -> b t-go)"))
    assert shown(it) == ["walker/a", "inner/y"]
    assert dropped(it) == ["breakpoint t-ab dropped: no transition named 't-ab'"]
    it.breakpoints.add("inner/x")
    it.update(PROGRAM.replace("(state y)", "(state y (onentry [ticks = 0]))")
              .replace("(state x)", "(state z)").replace("x -> y", "z -> y")
              .replace("(spawn inner x)", "(spawn inner z)"))
    assert shown(it) == ["walker/a", "inner/y", "inner/z"]  # y changed, x renamed
    assert len(dropped(it)) == 1


def test_two_candidates_for_a_rename_move_nothing():
    it, _ = start(PROGRAM, "local", "t-ab")
    it.update(PROGRAM.replace("(ontime 30 a -> b t-ab)",
                              "(ontime 30 a -> b t-one) (ontime 30 a -> b t-two)"))
    assert shown(it) == []
    assert len(dropped(it)) == 1


def test_under_the_paper_policy_renames_still_drop():
    it, _ = start(PROGRAM, "paper", "walker/a", "t-ab")
    it.update(rename_a(PROGRAM).replace("t-ab", "t-go"))
    assert shown(it) == []
    assert [m.split(":")[0] for m in dropped(it)] == ["breakpoint walker/a dropped",
                                                     "breakpoint t-ab dropped"]


TWINS = """
(machine one (state s (machine inner (state x) (state y)) (onentry (spawn inner x))))
(machine two (state s (machine inner (state x) (state y)) (onentry (spawn inner x))))
(spawn one s)
(spawn two s)
"""


def test_a_machine_state_form_moves_only_when_every_machine_of_that_name_agrees():
    it, _ = start(TWINS, "local", "inner/y", "one/s/inner/y")
    first = TWINS.replace("(state x) (state y)) (onentry (spawn inner x))))\n(machine two",
                          "(state x) (state z)) (onentry (spawn inner x))))\n(machine two")
    result = it.update(first)
    assert ("state", "one/s/inner/y", "one/s/inner/z") in result.renamed
    assert shown(it) == ["inner/y", "one/s/inner/z"]  # two's inner still has y
    it.update(first.replace("(state x) (state y))", "(state x) (state z))"))
    assert shown(it) == ["inner/z", "one/s/inner/z"] and dropped(it) == []
