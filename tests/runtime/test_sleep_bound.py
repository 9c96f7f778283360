"""`lrp.sleep` has one bound, a day, with one message for the manual and the real clock
(issue 6: 1e300 s gave 300-digit timestamps on one and an OverflowError on the other)."""

from __future__ import annotations

import pytest

import lrp
from lrp.runtime.evaluator import MAX_SLEEP_S

from .helpers import kinds


def sleeper(duration: str, clock: lrp.Clock) -> lrp.Interpreter:
    program = lrp.parse(f"(machine m (state a (onentry [lrp.sleep({duration})]))) (spawn m a)")
    return lrp.Interpreter(program, {}, clock)


CLOCKS = {"manual": lrp.ManualClock, "real": lrp.MonotonicClock}


@pytest.mark.parametrize("clock", CLOCKS, ids=str)
@pytest.mark.parametrize(("duration", "shown"), [
    ("1e300", "1e+300"), ("86400.5", "86400.5"), ("10**400", "1000000000"),
])
def test_a_sleep_longer_than_a_day_is_refused_on_either_clock(clock, duration, shown):
    made = CLOCKS[clock]()
    it = sleeper(duration, made)
    [notification] = it.notifications
    assert notification.message.startswith(
        f"ValueError: lrp.sleep() sleeps at most 86400 seconds (a day), got {shown}"
    )
    assert made.now() < 60_000  # nothing slept, nothing jumped


def test_a_sleep_of_exactly_a_day_is_fine_on_the_manual_clock():
    clock = lrp.ManualClock()
    it = sleeper(str(int(MAX_SLEEP_S)), clock)
    assert kinds(it) == []
    assert clock.now() == MAX_SLEEP_S * 1000.0


@pytest.mark.parametrize("duration", ["float('inf')", "float('nan')", "-1", "True"])
def test_what_is_not_a_duration_keeps_its_message(duration):
    it = sleeper(duration, lrp.ManualClock())
    [notification] = it.notifications
    assert "lrp.sleep() needs a finite non-negative number of seconds" in notification.message
