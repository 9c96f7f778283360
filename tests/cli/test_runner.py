"""The run loop's pacing, with wall time faked: nothing here sleeps."""

from __future__ import annotations

import math

import pytest

from lrp.runtime.pacing import Pacing, parse_speed_factor


class FakeWall:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_real_time_factor_keeps_simulated_time_at_speed_times_wall_time():
    wall = FakeWall()
    pacer = Pacing(speed=2.0, wall=wall)
    waits = [pacer.pace(10.0)]
    wall.now += 0.001  # a step that took 1 ms of work
    waits.append(pacer.pace(20.0))
    waits.append(pacer.pace(1020.0))  # a block slept 1 s of simulated time
    assert [round(w, 6) for w in waits] == [0.0, 0.004, 0.504]


def test_real_time_factor_does_not_rush_to_catch_up_after_a_long_stall():
    wall = FakeWall()
    pacer = Pacing(speed=1.0, wall=wall)
    pacer.pace(0.0)
    wall.now += 5.0  # stalled for 5 s of wall time
    assert pacer.pace(10.0) <= 0  # behind: no wait, and the reference moves
    assert round(pacer.pace(20.0), 6) == 0.01


def test_fixed_delay_waits_the_delay_after_each_step_and_may_change():
    pacer = Pacing(delay_ms=25.0)
    assert pacer.pace(0.0) == pacer.pace(1000.0) == 0.025
    pacer.delay_ms = 0.0
    assert pacer.pace(5.0) == 0.0


def test_the_speed_a_page_may_ask_for():
    assert parse_speed_factor("max") == math.inf and parse_speed_factor(10) == 10.0
    for bad in (0.5, 11, "fast", True, None):
        with pytest.raises(ValueError):
            parse_speed_factor(bad)
