"""The run loop's pacing, with wall time faked: nothing here sleeps."""

from __future__ import annotations

import pytest

from lrp.cli import runner


class FakeTime:
    def __init__(self) -> None:
        self.now = 0.0
        self.slept: list[float] = []

    def perf_counter(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(round(seconds, 6))
        self.now += seconds


@pytest.fixture
def fake_time(monkeypatch):
    fake = FakeTime()
    monkeypatch.setattr(runner, "time", fake)
    return fake


def test_real_time_factor_keeps_simulated_time_at_speed_times_wall_time(fake_time):
    pacer = runner.RealTimeFactor(2.0)
    pacer.pace(10.0)
    fake_time.now += 0.001  # a step that took 1 ms of work
    pacer.pace(20.0)
    pacer.pace(1020.0)  # a block slept 1 s of simulated time
    assert fake_time.slept == [0.005, 0.004, 0.5]


def test_real_time_factor_does_not_rush_to_catch_up_after_a_long_stall(fake_time):
    pacer = runner.RealTimeFactor(1.0)
    fake_time.now += 5.0  # stalled for 5 s of wall time
    pacer.pace(10.0)
    pacer.pace(20.0)
    assert fake_time.slept == [0.01]


def test_fixed_delay_sleeps_the_delay_after_each_step(fake_time):
    pacer = runner.FixedDelay(25.0)
    pacer.pace(0.0)
    pacer.pace(1000.0)
    runner.FixedDelay(0.0).pace(5.0)
    assert fake_time.slept == [0.025, 0.025]
