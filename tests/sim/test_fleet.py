"""Several robots in one world (`lrp.sim.fleet`, behind ``lrp sim-node --robots N``)."""

from __future__ import annotations

import math

import pytest

from lrp.runtime.devices import Wheel
from lrp.sim.fleet import Fleet


def drive(fleet: Fleet, index: int, left: float, right: float, steps: int) -> None:
    for _ in range(steps):
        robot = fleet.robots[index]
        robot.stop_wheel()
        robot.queue_travel(Wheel.LEFT, left)
        robot.queue_travel(Wheel.RIGHT, right)
        fleet.advance(10)


def gap(fleet: Fleet, a: int, b: int) -> float:
    pa, pb = fleet.robots[a].pose, fleet.robots[b].pose
    return math.hypot(pa.x - pb.x, pa.y - pb.y) - 2 * fleet.radius


def test_robots_start_apart_and_out_of_obstacles():
    fleet = Fleet("line", 4)
    assert fleet.robots[0].pose == fleet.world.start
    for i in range(4):
        assert fleet.robots[i].clearance() > 0
        for j in range(i + 1, 4):
            assert gap(fleet, i, j) >= 0


def test_a_robot_driving_into_another_pushes_it_and_feels_it_with_its_bumper():
    fleet = Fleet("line", 2)
    behind_start, ahead_start = fleet.robots[1].pose, fleet.robots[0].pose
    assert ahead_start.x > behind_start.x  # robot 1 starts behind robot 0, facing it
    assert fleet.range(1) == pytest.approx(gap(fleet, 0, 1), abs=1e-6)
    drive(fleet, 1, 1.0, 1.0, 300)  # 3 s at 100 mm/s: it reaches robot 0 and pushes on
    assert gap(fleet, 0, 1) > -1e-3  # never through each other
    assert fleet.robots[0].pose.x > ahead_start.x + 50  # pushed
    assert fleet.bumper(1) and not fleet.bumper(0)  # robot 0 was hit from behind
    assert fleet.range(1) < 1.0


def test_each_robot_moves_by_its_own_commands():
    fleet = Fleet("line", 2)
    drive(fleet, 0, 1.0, -1.0, 50)  # robot 0 turns on the spot
    turned, still = fleet.robots[0].pose, fleet.robots[1].pose
    assert turned.theta != 0 and (turned.x, turned.y) == pytest.approx((500, 346), abs=1e-6)
    assert still == fleet.robots[1].world.start
    assert fleet.time_ms == 500 and fleet.robots[1].time_ms == 500


def test_a_fleet_needs_a_robot_and_room():
    with pytest.raises(ValueError, match="at least one robot"):
        Fleet("line", 0)
