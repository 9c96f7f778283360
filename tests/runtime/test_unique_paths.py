"""Instance paths stay unique across live updates (R5, R6), under both policies.

A state may spawn a machine declared further out (here the top-level `k`). Renaming a
machine nested in that state to the same name `k` used to give the renamed instance the path
the outer machine's instance already had: two live instances `outer/s/k`. Found by
`test_update_properties` (with recursive spawns, which only made the paths long); these are
its shrunk cases.
"""

from __future__ import annotations

import pytest

import lrp
from lrp import NotificationKind as Kind
from lrp.runtime.planner import LiveInstance, plan_update

from .helpers import kinds, steps
from .test_properties import check_invariants

OUTER = """
(machine outer
  (state s (onentry (spawn m a)) (onentry (spawn k a))
    (machine m (var v := [1]) (state a (running [v = v + 1])))))
(machine k (var w := [1]) (state a (running [w = w + 1])))
(spawn outer s)
"""

# k/b spawns n; n's state b spawns the top-level k again (recursively) and its own m
RECURSIVE = """
(machine k
  (state b (onentry (spawn n a))
    (machine n
      (state a)
      (state b (onentry (spawn k b)) (onentry (spawn m a))
        (machine m (state a)))
      (eps a -> b))))
(spawn k b)
"""


def paths(it: lrp.Interpreter) -> list[str]:
    return [instance.path for instance in it.instances()]


def machines(it: lrp.Interpreter) -> dict[str, str]:
    return {instance.path: instance.machine.path for instance in it.instances()}


def renamed_onto_k(along: bool) -> str:
    """OUTER with the nested m renamed to k; with `along`, its spawn renamed too."""
    text = OUTER.replace("(machine m ", "(machine k ")
    return text.replace("(spawn m a)", "(spawn k a)") if along else text


@pytest.mark.parametrize("along", [False, True], ids=["spawn-kept", "spawn-renamed"])
def test_a_machine_renamed_onto_a_live_sibling_path_is_stopped_not_doubled(make, clock, along):
    it = make(OUTER)
    steps(it, 3)
    assert machines(it) == {"outer": "outer", "outer/s/m": "outer/s/m", "outer/s/k": "k"}
    entered, variables = it.instance("outer/s/k").entered_at, it.variables("outer/s/k")
    result = it.update(renamed_onto_k(along))
    assert result.applied
    assert result.renamed == [("machine", "outer/s/m", "outer/s/k")]
    assert result.restarts == [(
        "outer/s/m", "stopped", "machine 'outer/s/m' was renamed to 'outer/s/k', but "
        "another live instance has the path 'outer/s/k'")]
    # the instance that was already there goes on untouched; the renamed one is gone
    assert machines(it) == {"outer": "outer", "outer/s/k": "k"}
    assert it.instance("outer/s/k").entered_at == entered
    assert it.variables("outer/s/k") == variables
    assert Kind.INSTANCE_STOPPED in kinds(it)
    steps(it, 2)
    check_invariants(it)
    assert it.variables("outer/s/k") == {"w": variables["w"] + 2}


@pytest.mark.parametrize("along", [False, True], ids=["spawn-kept", "spawn-renamed"])
def test_the_same_rename_restarts_the_program_under_paper(make, clock, along):
    it = make(OUTER, update_policy="paper")
    steps(it, 3)
    result = it.update(renamed_onto_k(along))
    assert [action for _, action, _ in result.restarts] == ["program"]
    # after the restart `k` in state s names the nested machine: one instance, the nested k
    assert machines(it) == {"outer": "outer", "outer/s/k": "outer/s/k"}
    check_invariants(it)


def test_a_renamed_machine_that_takes_a_free_path_still_continues(make, clock):
    it = make(OUTER)
    steps(it, 3)
    result = it.update(OUTER.replace("(machine m ", "(machine j ")
                       .replace("(spawn m a)", "(spawn j a)"))
    assert result.renamed == [("machine", "outer/s/m", "outer/s/j")] and not result.restarts
    assert machines(it) == {"outer": "outer", "outer/s/j": "outer/s/j", "outer/s/k": "k"}
    assert it.variables("outer/s/j") == {"v": 4}


@pytest.mark.parametrize("policy", ["local", "paper"])
def test_recursive_spawns_and_a_rename_onto_the_outer_name_keep_paths_unique(
    make, clock, policy
):
    it = make(RECURSIVE, update_policy=policy)
    steps(it, 2)  # k/b/n enters b: spawns k (again) and m
    assert machines(it)["k/b/n/b/k"] == "k"
    assert machines(it)["k/b/n/b/m"] == "k/b/n/b/m"
    it.update(RECURSIVE.replace("(machine m ", "(machine k "))
    check_invariants(it)
    for _ in range(4):
        clock.advance(10)
        it.step()
        check_invariants(it)
        assert len(paths(it)) == len(set(paths(it)))


def test_the_planner_stops_the_renamed_instance_whose_new_path_is_held():
    live = (LiveInstance("outer", "outer", "s"),
            LiveInstance("outer/s/m", "outer/s/m", "a", "outer"),
            LiveInstance("outer/s/k", "k", "a", "outer"))
    plan = plan_update(lrp.parse(OUTER), lrp.parse(renamed_onto_k(False)), live)
    assert plan.renamed == (("machine", "outer/s/m", "outer/s/k"),)
    assert [(r.path, r.new_path, r.action) for r in plan.restarts] == [
        ("outer/s/m", "outer/s/m", "stopped")]
    # with nothing live at outer/s/k, the rename moves the instance there
    free = plan_update(lrp.parse(OUTER), lrp.parse(renamed_onto_k(False)), live[:2])
    assert free.renamed == plan.renamed and free.restarts == ()
