"""Triggers and atomicity, rules R9-R10."""

from __future__ import annotations

import numpy as np
import pytest

from lrp import NotificationKind as Kind

from .helpers import kinds, only, steps

# -- R9: events ----------------------------------------------------------------------------


def test_R9_a_named_event_occurs_when_its_block_is_true(make):
    it = make("(var go := [False]) (machine m (state a) (state b) (event e [go]) (on e a -> b))"
              " (spawn m a)")
    it.step()
    assert it.active_states() == ["m/a"]
    it.set_variable("go", True)
    it.step()
    assert it.active_states() == ["m/b"]


def test_R9_an_inline_event_occurs_when_its_block_is_true(make):
    it = make("(var x := [0]) (machine m (state a (running [x = x + 1])) (state b)"
              " (on [x > 3] a -> b)) (spawn m a)")
    steps(it, 4)
    assert it.active_states() == ["m/a"]
    it.step()
    assert it.active_states() == ["m/b"]


@pytest.mark.parametrize("condition", ["np.bool_(True)", "np.int64(5) > 3", "np.array([2]).all()"])
def test_R9_a_numpy_boolean_counts_as_a_boolean(make, condition):
    it = make(f"(machine m (state a) (state b) (on [{condition}] a -> b)) (spawn m a)", np=np)
    it.step()
    assert it.active_states() == ["m/b"]
    assert it.notifications == []


def test_R9_a_numpy_false_does_not_occur(make):
    it = make("(machine m (state a) (state b) (on [np.bool_(False)] a -> b)) (spawn m a)", np=np)
    it.step()
    assert it.active_states() == ["m/a"]
    assert it.notifications == []


def test_R9_an_event_is_evaluated_at_most_once_per_instance_per_step(make):
    calls: list[int] = []

    def poll() -> bool:
        calls.append(1)
        return False

    it = make("""
        (machine m (state a) (state b) (state c) (event e [poll()])
          (on e a -> b) (on e *-> c) (on e a -> c))
        (spawn m a)""", poll=poll)
    steps(it, 4)
    assert len(calls) == 4


def test_R9_an_events_value_is_reused_by_later_transitions_in_the_step(make):
    values = iter([False, True])  # a second evaluation would see True
    it = make("(machine m (state a) (state b) (state c) (event e [next(values)])"
              " (on e a -> b) (on e a -> c)) (spawn m a)", values=values)
    it.step()
    assert it.active_states() == ["m/a"]


def test_R9_each_instance_evaluates_its_own_events(make):
    it = make("""
        (machine left (state s (onentry (spawn w a))))
        (machine right (state s (onentry (spawn w a))))
        (machine w (var ready := [False]) (event e [ready]) (state a) (state b) (on e a -> b))
        (spawn left s) (spawn right s)""")
    it.set_variable("ready", True, instance="right/s/w")
    it.step()
    assert it.active_states() == ["left/s", "left/s/w/a", "right/s", "right/s/w/b"]


def test_R9_eps_fires_on_the_first_step_after_entry(make):
    it = make("(machine m (state a) (state b) (state c) (eps a -> b) (eps b -> c)) (spawn m a)")
    assert it.active_states() == ["m/a"]
    it.step()
    assert it.active_states() == ["m/b"]
    it.step()
    assert it.active_states() == ["m/c"]


def test_R9_ontime_fires_once_the_timeout_has_passed_since_entry(make, clock):
    it = make("(machine m (state a) (state b) (ontime 500 a -> b)) (spawn m a)")
    clock.advance(499)
    it.step()
    assert it.active_states() == ["m/a"]
    clock.advance(1)
    it.step()
    assert it.active_states() == ["m/b"]


def test_R9_ontime_counts_from_state_entry_not_from_spawn(make, clock):
    it = make("(var go := [False]) (machine m (state a) (state b) (state c)"
              " (on [go] a -> b) (ontime 500 b -> c)) (spawn m a)")
    clock.advance(300)
    it.set_variable("go", True)
    it.step()
    assert it.active_states() == ["m/b"]
    clock.advance(499)
    it.step()
    assert it.active_states() == ["m/b"]
    clock.advance(1)
    it.step()
    assert it.active_states() == ["m/c"]


def test_R9_ontime_zero_fires_on_the_first_step(make):
    it = make("(machine m (state a) (state b) (ontime 0 a -> b)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/b"]


def test_R9_ontime_reads_its_variable_at_every_check(make, clock):
    it = make("(machine m (var t := [1000]) (state a) (state b) (ontime t a -> b)) (spawn m a)")
    clock.advance(600)
    it.step()
    assert it.active_states() == ["m/a"]
    it.set_variable("t", 500, instance="m")
    it.step()
    assert it.active_states() == ["m/b"]


@pytest.mark.parametrize("value", ["250", "250.0", "np.int64(250)", "np.float64(250)"])
def test_R9_ontime_variable_may_be_any_real_number_found_lexically(make, clock, value):
    it = make(f"""
        (var t := [{value}])
        (machine m (state s (machine c (state a) (state b) (ontime t a -> b))
                            (onentry (spawn c a))))
        (spawn m s)""", np=np)
    clock.advance(250)
    it.step()
    assert it.active_states() == ["m/s", "m/s/c/b"]
    assert it.notifications == []


def test_R9_a_wildcard_to_the_active_state_exits_and_reenters_it(make, clock):
    log: list[str] = []
    it = make("""
        (var kick := [False])
        (machine m
          (state a (onentry [log.append("enter")]) (onexit [log.append("exit")]))
          (state b)
          (on [kick] *-> a)
          (ontime 100 a -> b))
        (spawn m a)""", log=log)
    clock.advance(80)
    it.set_variable("kick", True)
    it.step()
    assert log == ["enter", "exit", "enter"]
    assert it.last_transition("m") == "a->a"
    it.set_variable("kick", False)
    clock.advance(80)  # 160 ms since the spawn, 80 since the re-entry: the timer restarted
    it.step()
    assert it.active_states() == ["m/a"]
    clock.advance(20)
    it.step()
    assert it.active_states() == ["m/b"]


def test_R9_a_wildcard_fires_from_every_state_of_its_machine(make):
    it = make("(var go := [False]) (machine m (state a) (state b) (state w)"
              " (eps a -> b) (on [go] *-> w)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/b"]
    it.set_variable("go", True)
    it.step()
    assert it.active_states() == ["m/w"]


# -- R10: atomicity and lrp.sleep ----------------------------------------------------------


def test_R10_no_event_is_evaluated_while_a_block_runs(make):
    log: list[str] = []
    it = make("""
        (machine m
          (state a (running [log.append("begin"); lrp.sleep(1); log.append("end")]))
          (state b)
          (event e [log.append("event") or False])
          (on e a -> b))
        (spawn m a)""", log=log)
    steps(it, 2)
    assert log == ["event", "begin", "end", "event", "begin", "end"]


def test_R10_lrp_sleep_blocks_for_that_much_interpreter_time(make, clock):
    it = make("(machine m (state a (onentry [lrp.sleep(2)]))) (spawn m a)")
    assert clock.now() == 2000.0
    assert it.time() == 2000.0


def test_R10_time_spent_in_lrp_sleep_counts_towards_ontime(make):
    it = make("(machine m (state a (running [lrp.sleep(0.1)])) (state b) (ontime 250 a -> b))"
              " (spawn m a)")
    steps(it, 3)
    assert it.active_states() == ["m/a"]
    it.step()
    assert it.active_states() == ["m/b"]


@pytest.mark.parametrize("duration", ["-1", "float('nan')", "float('inf')", "True", "'2'"])
def test_R10_lrp_sleep_refuses_what_is_not_a_duration(make, clock, duration):
    it = make(f"(machine m (state a (onentry [lrp.sleep({duration})]))) (spawn m a)")
    assert clock.now() == 0.0
    assert "ValueError: lrp.sleep() needs a finite non-negative number" in \
        only(it, Kind.EXCEPTION).message


def test_R10_lrp_sleep_accepts_numpy_numbers(make, clock):
    it = make("(machine m (state a (onentry [lrp.sleep(np.int64(1))]))) (spawn m a)", np=np)
    assert clock.now() == 1000.0
    assert kinds(it) == []
