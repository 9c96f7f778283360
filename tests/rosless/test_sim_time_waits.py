"""Waiting for simulated time (``lrp run --ros2 --use-sim-time``) without ROS: a fake
transport's /clock and a fake wall clock stand for the node and the time that passes while
the run waits. A /clock that stands still is reported (once while it stands still), a
transport whose node hears nothing more ends the wait with an error, and a run that starts
before the first /clock counts its time from that one (CI once hung on a run waiting for a
clock that would never move, silently)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from lrp.ros import backend as ros_backend
from lrp.ros.backend import STALL_WARN_S, RosClock, RosPacer
from lrp.runtime.backend import BackendError


class FakeTransport:
    """ROS time in s (`seconds`), a log, and a failure that the test can set."""

    def __init__(self, seconds: float = 0.0) -> None:
        self.seconds = seconds
        self.logged: list[tuple[str, str]] = []
        self.problem: str | None = None

    def now_seconds(self) -> float:
        return self.seconds

    def log(self, level: str, text: str) -> None:
        self.logged.append((level, text))

    def failure(self) -> str | None:
        return self.problem


class Wall:
    """Wall time that moves only when the clock waits (`pause`), by 50 ms a pause (a busy
    machine: each short pause takes longer); each pause may also run `then` (what the
    simulator does meanwhile)."""

    def __init__(self) -> None:
        self.s = 0.0
        self.then: Callable[[float], None] = lambda s: None

    def __call__(self) -> float:
        return self.s

    def pause(self, seconds: float) -> None:
        self.s += max(seconds, 0.05)
        self.then(self.s)


def clock(transport: FakeTransport, wall: Wall) -> RosClock:
    return RosClock(transport, True, wall=wall, pause=wall.pause)


def test_a_clock_that_moves_ends_the_wait_with_nothing_logged():
    transport, wall = FakeTransport(100.0), Wall()
    ros_clock = clock(transport, wall)

    def simulator(s: float) -> None:
        transport.seconds = 100.0 + s  # simulated time runs at wall speed

    wall.then = simulator
    ros_clock.wait_until(250.0)
    assert ros_clock.now() >= 250.0 and transport.logged == []


def test_a_clock_that_stands_still_is_reported_once_then_its_moving_on_again():
    transport, wall = FakeTransport(100.0), Wall()
    ros_clock = clock(transport, wall)
    stall_ends = 4 * STALL_WARN_S  # wall s: the simulator stands still until then

    def simulator(s: float) -> None:
        if s >= stall_ends:
            transport.seconds = 100.5

    wall.then = simulator
    ros_clock.wait_until(100.0)  # ms
    assert wall.s >= stall_ends
    assert [level for level, _ in transport.logged] == ["warn", "info"]
    warning = transport.logged[0][1]
    assert "/clock has not moved" in warning and "at 0.000 s" in warning
    assert "Ctrl-C or SIGTERM stops the run" in warning
    assert "moves again (at 0.500 s)" in transport.logged[1][1]
    assert ros_clock.stalls == 1


def test_every_time_the_clock_stands_still_again_it_is_reported_again():
    transport, wall = FakeTransport(1.0), Wall()
    ros_clock = clock(transport, wall)
    moves = iter([2 * STALL_WARN_S, 5 * STALL_WARN_S])
    due = next(moves)

    def simulator(s: float) -> None:
        nonlocal due
        if s >= due:
            transport.seconds += 0.01
            due = next(moves, float("inf"))

    wall.then = simulator
    ros_clock.wait_until(10.0)
    ros_clock.wait_until(20.0)
    assert [level for level, _ in transport.logged] == ["warn", "info", "warn", "info"]


def test_a_node_that_hears_nothing_more_ends_the_wait_with_its_reason():
    transport, wall = FakeTransport(1.0), Wall()
    ros_clock = clock(transport, wall)

    def spin_thread_dies(s: float) -> None:
        if s >= 1.0:
            transport.problem = "error: ROS 2: the node's spin thread stopped on X"

    wall.then = spin_thread_dies
    with pytest.raises(BackendError, match="spin thread stopped on X"):
        ros_clock.wait_until(10.0)


def test_before_the_first_clock_time_stands_at_0_and_then_counts_from_it():
    transport, wall = FakeTransport(0.0), Wall()
    ros_clock = clock(transport, wall)
    assert ros_clock.now() == 0.0 and ros_clock.origin_s == 0.0

    came: float | None = None

    def first_clock(s: float) -> None:
        nonlocal came
        if s >= 1.0:  # a simulator that started long ago
            came = s if came is None else came
            transport.seconds = 57.25 + (s - came)

    wall.then = first_clock
    ros_clock.wait_until(500.0)
    assert ros_clock.origin_s == 57.25
    assert 500.0 <= ros_clock.now() < 600.0  # not 57 s: the run began at the first /clock


def test_a_wait_before_any_clock_is_reported_as_such():
    transport, wall = FakeTransport(0.0), Wall()
    ros_clock = clock(transport, wall)

    def late_simulator(s: float) -> None:
        if s >= 2 * STALL_WARN_S:
            transport.seconds = 3.0 + (s - 2 * STALL_WARN_S)

    wall.then = late_simulator
    ros_clock.wait_until(10.0)
    assert "no /clock message has come yet" in transport.logged[0][1]


def test_the_pacer_waits_for_simulated_time_through_the_clock(monkeypatch):
    transport, wall = FakeTransport(5.0), Wall()
    ros_clock = clock(transport, wall)
    waited: list[float] = []
    monkeypatch.setattr(ros_clock, "wait_until", waited.append)
    owner: Any = type("Backend", (), {"clock": ros_clock})()
    pacer = RosPacer(owner, 10.0)
    assert pacer.pace(0.0) == 0.0 and pacer.pace(10.0) == 0.0
    assert waited == [10.0, 20.0]


def test_the_backend_ends_the_run_when_the_node_hears_nothing_more():
    backend = ros_backend.RosBackend(2)
    backend.transport = FakeTransport(1.0)
    backend.after_step(10.0)  # nothing wrong: nothing happens
    backend.transport.problem = "error: ROS 2: the node's spin thread stopped on X"
    with pytest.raises(BackendError, match="stopped on X"):
        backend.after_step(10.0)
