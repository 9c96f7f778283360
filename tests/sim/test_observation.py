"""What UIs, bridges and programs see: device bindings, observations, labelled trajectories."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest

from lrp.sim import Observation, Pose, Sample, Simulation

from .helpers import empty_world, straight_line_world


def test_bindings_offer_the_paper_devices_and_a_pose_probe(empty: Simulation) -> None:
    devices = empty.bindings()
    assert set(devices) == {"motors", "leftmotor", "rightmotor", "light", "bumper", "range",
                            "robot"}
    devices["motors"].forward(100)
    empty.advance(1000)
    robot = devices["robot"]
    assert (robot.x, robot.y, robot.theta) == pytest.approx((1600.0, 1500.0, 0.0))
    assert robot.pose == empty.pose
    assert "x=1600.0" in repr(robot)


@pytest.mark.parametrize("bad", ["abc", None, True, [1]])
def test_motor_commands_reject_non_numbers(empty: Simulation, bad: object) -> None:
    with pytest.raises(TypeError, match=r"leftmotor.forward: expected a distance in mm"):
        empty.bindings()["leftmotor"].forward(bad)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_motor_commands_reject_non_finite_distances(empty: Simulation, bad: float) -> None:
    with pytest.raises(ValueError, match=r"motors.backward: distance must be finite"):
        empty.bindings()["motors"].backward(bad)


def test_a_negative_distance_drives_the_other_way(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(-30)
    empty.advance(1000)
    assert empty.pose.x == pytest.approx(1470.0)


def test_sensor_readings_have_the_documented_types() -> None:
    devices = Simulation(straight_line_world()).bindings()
    assert type(devices["light"].read()) is int
    assert type(devices["bumper"].is_pressed()) is bool
    assert type(devices["range"].read()) is float


def test_observe_is_a_frozen_json_ready_snapshot() -> None:
    simulation = Simulation(straight_line_world())
    simulation.set_label("moving")
    simulation.bindings()["motors"].forward(25)
    simulation.advance(100)
    observation = simulation.observe()
    assert isinstance(observation, Observation)
    with pytest.raises(dataclasses.FrozenInstanceError):
        observation.x = 0.0  # type: ignore[misc]
    data = json.loads(json.dumps(observation.to_dict()))
    assert data == {
        "time_ms": 100.0, "x": pytest.approx(1010.0), "y": 500.0, "theta": 0.0,
        "left_queue": [pytest.approx(15.0)], "right_queue": [pytest.approx(15.0)],
        "light": 20, "bumper": False, "range_mm": pytest.approx(1000.0), "moving": True,
        "label": "moving",
    }


def test_trajectory_samples_carry_the_label_set_by_the_runner(empty: Simulation) -> None:
    empty.set_label("moving")
    empty.advance(20)
    empty.set_label("looking")
    empty.advance(10)
    assert [(s.t_ms, s.label) for s in empty.trajectory()] == [
        (0.0, None), (10.0, "moving"), (20.0, "moving"), (30.0, "looking")]
    assert empty.trajectory()[0] == Sample(0.0, 1500.0, 1500.0, 0.0)


def test_the_trajectory_is_a_snapshot(empty: Simulation) -> None:
    before = empty.trajectory()
    empty.advance(50)
    assert len(before) == 1 and len(empty.trajectory()) == 6


def test_simulation_accepts_a_world_a_name_or_a_path(tmp_path: Path) -> None:
    assert Simulation("oval").world.name == "oval"
    world = empty_world(start=Pose(100.0, 100.0, 0.0))
    assert Simulation(world).pose == Pose(100.0, 100.0, 0.0)
    path = tmp_path / "tiny.toml"
    path.write_text("[arena]\nsize = [400, 400]\n[robot]\nstart = { x = 200, y = 100 }\n")
    assert Simulation(path).pose == Pose(200.0, 100.0, 0.0)


def test_a_trajectory_limit_keeps_only_the_latest_samples() -> None:
    simulation = Simulation(empty_world(), trajectory_limit=5)
    simulation.advance(100)
    assert [s.t_ms for s in simulation.trajectory()] == [60.0, 70.0, 80.0, 90.0, 100.0]
