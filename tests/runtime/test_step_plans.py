"""Step plans (runtime/triggers.py): what a state's transitions need is worked out once per
state and program version, and must follow every live update and restart."""

from __future__ import annotations

import dataclasses

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, steps


def test_a_transition_added_by_an_update_to_a_state_that_did_not_change_is_checked(make):
    source = "(var go := [True]) (machine m (state a) (state b)) (spawn m a)"
    it = make(source)
    steps(it, 2)  # state a is planned, with no candidates
    it.update(source.replace("(state b))", "(state b) (on [go] a -> b))"))
    it.step()
    assert it.active_states() == ["m/b"]


def test_a_transition_removed_by_an_update_is_no_longer_checked(make):
    calls: list[int] = []

    def poll() -> bool:
        calls.append(1)
        return False

    source = "(machine m (state a) (state b) (event e [poll()]) (on e a -> b)) (spawn m a)"
    it = make(source, poll=poll)
    steps(it, 2)
    it.update(source.replace(" (on e a -> b)", ""))
    steps(it, 2)
    assert len(calls) == 2


def test_a_target_state_added_by_an_update_makes_its_transition_fire(make):
    it = make("(machine m (state a) (eps a -> b)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/a"] and kinds(it) == [Kind.MISSING_STATE]
    it.update("(machine m (state a) (state b) (eps a -> b)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/b"]


def test_an_event_named_once_by_its_own_machine_is_evaluated_once_per_step(make):
    calls: list[int] = []

    def poll() -> bool:
        calls.append(1)
        return False

    it = make("(machine m (state a) (state b) (event e [poll()]) (on e *-> b)) (spawn m a)",
              poll=poll)
    steps(it, 3)
    assert len(calls) == 3


def test_an_event_named_by_its_machine_and_a_nested_one_is_shared_within_the_step(make):
    values = iter([False, True, True, True])  # a second evaluation in a step would see True
    it = make("""
        (machine outer (event e [next(values)])
          (state s
            (machine inner (state i) (state j) (on e i -> j))
            (onentry (spawn inner i)))
          (state t)
          (on e s -> t))
        (spawn outer s)""", values=values)
    it.step()
    assert it.active_states() == ["outer/s", "outer/s/inner/i"]


def test_an_event_renamed_by_an_update_is_resolved_anew(make):
    source = ("(var go := [True]) (machine m (state a) (state b) (event e [go])"
              " (on e a -> b)) (spawn m a)")
    it = make(source.replace("(on e a -> b)", "(on f a -> b)"))
    it.step()
    assert it.active_states() == ["m/a"] and kinds(it) == [Kind.MISSING_EVENT]
    it.update(source)
    it.step()
    assert it.active_states() == ["m/b"]


def test_an_ontime_variable_changed_between_steps_counts_at_the_next_check(make, clock):
    it = make("(machine m (var wait := [1000]) (state a) (state b) (ontime wait a -> b))"
              " (spawn m a)")
    clock.advance(500)
    it.step()
    assert it.active_states() == ["m/a"]
    it.set_variable("wait", 400, instance="m")
    it.step()
    assert it.active_states() == ["m/b"]


def test_an_ontime_variable_that_is_not_a_duration_is_reported_and_never_fires(make, clock):
    it = make("(machine m (var wait := ['soon']) (state a) (state b) (ontime wait a -> b))"
              " (spawn m a)")
    clock.advance(10_000)
    steps(it, 2)
    assert it.active_states() == ["m/a"] and kinds(it) == [Kind.BAD_TIMEOUT]


def test_a_new_version_sharing_the_state_objects_is_planned_anew(make):
    """A program value built from the old one keeps its State objects: the plan must still
    follow the machine's new transitions."""
    source = "(var go := [True]) (machine m (state a) (state b) (on [go] a -> b)) (spawn m a)"
    it = make(source.replace("(on [go] a -> b)", ""))
    it.step()
    machine = it.program.machines[0]
    edited = lrp.parse(source).machines[0]
    program = dataclasses.replace(
        it.program, machines=(dataclasses.replace(machine, transitions=edited.transitions),))
    assert program.machines[0].states[0] is machine.states[0]
    assert it.update(program).applied
    it.step()
    assert it.active_states() == ["m/b"]
