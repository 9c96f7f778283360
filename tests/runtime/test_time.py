"""Time and running, rules R11-R12: injected clocks, pausing, single steps, run() and restart."""

from __future__ import annotations

import pytest

import lrp

from .helpers import steps

TIMEOUT = "(machine m (state a) (state b) (ontime 500 a -> b)) (spawn m a)"

# -- R11: clocks and interpreter time ------------------------------------------------------


def test_R11_manual_clock_moves_only_when_told():
    clock = lrp.ManualClock()
    assert clock.now() == 0.0
    clock.advance(250)
    assert clock.now() == 250.0
    clock.sleep(50)
    assert clock.now() == 300.0
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="forward by a finite amount"):
            clock.advance(bad)
    assert clock.now() == 300.0


def test_R11_the_default_clock_is_monotonic_and_any_clock_like_object_works():
    assert isinstance(lrp.Interpreter("").clock, lrp.MonotonicClock)

    class TenthClock:
        def __init__(self) -> None:
            self.ms = 0.0

        def now(self) -> float:
            return self.ms

        def sleep(self, ms: float) -> None:
            self.ms += ms

    clock = TenthClock()
    assert isinstance(clock, lrp.Clock)
    it = lrp.Interpreter(TIMEOUT, clock=clock)
    clock.ms = 500
    it.step()
    assert it.active_states() == ["m/b"]


def test_R11_interpreter_time_starts_at_zero_whatever_the_clock_reads(clock, make):
    clock.advance(10_000)
    it = make(TIMEOUT)
    assert it.time() == 0.0
    clock.advance(500)
    it.step()
    assert it.active_states() == ["m/b"]


def test_R11_time_while_paused_does_not_count_towards_ontime(make, clock):
    it = make(TIMEOUT)
    clock.advance(300)
    it.pause()
    assert it.paused
    clock.advance(10_000)
    assert it.time() == 300.0
    it.resume()
    assert not it.paused
    it.step()
    assert it.active_states() == ["m/a"]
    clock.advance(200)
    it.step()
    assert it.active_states() == ["m/b"]


def test_R11_pause_and_resume_twice_are_harmless(make, clock):
    it = make(TIMEOUT)
    it.pause()
    clock.advance(100)
    it.pause()
    clock.advance(100)
    it.resume()
    it.resume()
    clock.advance(50)
    assert it.time() == 50.0


def test_R11_a_step_while_paused_counts_as_one_step_period_10_ms_by_default(make, clock):
    it = make(TIMEOUT)
    it.pause()
    steps(it, 49)
    assert it.time() == 490.0
    assert it.active_states() == ["m/a"]
    it.step()  # the check happens at 500 ms
    assert it.active_states() == ["m/b"]
    assert it.paused


def test_R11_the_paused_step_period_is_the_run_delay_when_there_is_one(make):
    it = make(TIMEOUT)
    it.delay_ms = 100
    it.pause()
    steps(it, 4)
    assert it.active_states() == ["m/a"]
    it.step()
    assert it.active_states() == ["m/b"]


def test_R11_the_paused_step_period_can_be_set(make):
    it = make(TIMEOUT)
    assert it.paused_step_ms is None
    it.paused_step_ms = 250
    it.pause()
    it.step()
    assert it.time() == 250.0
    it.step()
    assert it.active_states() == ["m/b"]
    with pytest.raises(ValueError):
        it.paused_step_ms = -1


def test_R11_time_spent_inside_a_paused_step_counts_too(make, clock):
    it = make("(machine m (state a (running [lrp.sleep(0.1)]))) (spawn m a)")
    it.pause()
    it.step()
    assert it.time() == 110.0


def test_R11_time_stands_still_between_paused_steps(make, clock):
    it = make(TIMEOUT)
    it.pause()
    it.step()
    clock.advance(5_000)
    assert it.time() == 10.0
    it.step()
    assert it.time() == 20.0
    it.resume()
    clock.advance(30)
    assert it.time() == 50.0


def test_R11_paused_reads_true_inside_a_paused_step_and_resume_there_takes_effect(make, clock):
    seen: list[bool] = []
    holder: list[lrp.Interpreter] = []

    def resume_now() -> None:
        seen.append(holder[0].paused)
        holder[0].resume()

    it = make("(machine m (state a (running [resume_now()]))) (spawn m a)", resume_now=resume_now)
    holder.append(it)
    it.pause()
    it.step()
    assert seen == [True]
    assert not it.paused
    clock.advance(40)
    assert it.time() == 50.0


def test_R11_an_unpaused_step_takes_no_time_of_its_own(make, clock):
    it = make(TIMEOUT)
    steps(it, 100)
    assert it.time() == 0.0
    assert it.active_states() == ["m/a"]


# -- R12: run(), delay, restart, setting variables -----------------------------------------


def test_R12_run_loops_steps_spending_the_delay_on_the_clock(make, clock):
    seen: list[float] = []
    it = make("(machine m (state a (running [seen.append(lrp.now())]))) (spawn m a)", seen=seen)
    it.run(delay_ms=100, steps=4)
    assert seen == [0.0, 100.0, 200.0, 300.0]
    assert clock.now() == 400.0
    assert it.step_count == 4


def test_R12_a_delay_of_zero_is_allowed(make, clock):
    it = make("(machine m (state a)) (spawn m a)")
    it.run(delay_ms=0, steps=3)
    assert it.step_count == 3
    assert clock.now() == 0.0


def test_R12_the_delay_may_be_changed_while_running(make):
    seen: list[float] = []
    holder: list[lrp.Interpreter] = []

    def tick(now: float) -> None:
        seen.append(now)
        if len(seen) == 3:
            holder[0].delay_ms = 50

    it = make("(machine m (state a (running [tick(lrp.now())]))) (spawn m a)", tick=tick)
    holder.append(it)
    it.run(delay_ms=100, steps=6)
    assert seen == [0.0, 100.0, 200.0, 250.0, 300.0, 350.0]


@pytest.mark.parametrize("delay", [-1, float("nan"), float("inf")])
def test_R12_a_delay_must_be_a_finite_non_negative_number_of_ms(make, delay):
    it = make("")
    with pytest.raises(ValueError, match="delay_ms must be"):
        it.delay_ms = delay
    assert it.delay_ms == 0.0


def test_R12_restart_starts_from_scratch_without_exit_actions(make):
    log: list[str] = []
    it = make("""
        (var g := [log.append("init g") or 0])
        (machine m (var n := [0])
          (state a (onexit [log.append("exit a")]) (running [n = n + 1; g = g + 1])))
        (spawn m a)""", log=log)
    steps(it, 3)
    assert (it.variables(), it.variables("m")) == ({"g": 3}, {"n": 3})
    it.restart()
    assert log == ["init g", "init g"]
    assert (it.variables(), it.variables("m")) == ({"g": 0}, {"n": 0})
    assert it.active_states() == ["m/a"]


def test_R12_variables_can_be_set_from_outside_between_steps(make):
    it = make("(var speed := [1]) (var out := [0]) (machine m (var k := [2])"
              " (state a (running [out = speed * k]))) (spawn m a)")
    it.set_variable("speed", 10)
    it.set_variable("k", 3, instance="m")
    it.step()
    assert it.variables()["out"] == 30
    with pytest.raises(KeyError, match="no global 'nope' \\(known: speed, out\\)"):
        it.set_variable("nope", 1)
    with pytest.raises(KeyError, match="no live instance 'x'"):
        it.set_variable("k", 1, instance="x")
