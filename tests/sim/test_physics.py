"""Kinematics and contact: wheel queues, speed limit, exact turns, obstacles that stop the body."""

from __future__ import annotations

import math

import pytest
import shapely

from lrp.sim import Pose, Simulation, Wheel

from .helpers import box_ahead_world, empty_world, wall_world


def test_straight_travel_matches_the_command(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(300)
    empty.advance(5000)
    assert empty.pose == pytest.approx(Pose(1800.0, 1500.0, 0.0), abs=1e-9)


def test_backward_drives_the_other_way(empty: Simulation) -> None:
    empty.bindings()["motors"].backward(120)
    empty.advance(5000)
    assert empty.pose == pytest.approx(Pose(1380.0, 1500.0, 0.0), abs=1e-9)


def test_paper_bumpturn_rotates_exactly_half_a_turn_in_place(empty: Simulation) -> None:
    devices = empty.bindings()
    devices["rightmotor"].backward(100)
    devices["leftmotor"].forward(100)
    empty.advance(3000)
    x, y, theta = empty.pose
    assert (x, y) == pytest.approx((1500.0, 1500.0), abs=1e-9)
    assert theta == pytest.approx(-math.pi, abs=1e-12)


def test_one_wheel_pivots_about_the_other() -> None:
    simulation = Simulation(empty_world())
    base = simulation.spec.wheel_base
    simulation.bindings()["rightmotor"].forward(base * math.pi / 2)  # a quarter turn
    simulation.advance(5000)
    # The left wheel, at (1500, 1500 + base/2), stays put; the centre swings round it.
    assert simulation.pose == pytest.approx(
        Pose(1500.0 + base / 2, 1500.0 + base / 2, math.pi / 2), abs=1e-9
    )


def test_a_100_mm_command_takes_a_second_at_the_wheel_speed_limit(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(100)
    empty.advance(990)
    assert empty.pose.x == pytest.approx(1599.0)
    assert empty.observe().moving
    empty.advance(10)
    assert empty.pose.x == pytest.approx(1600.0)
    assert not empty.observe().moving


def test_commands_queue_up_per_wheel_and_run_one_after_another(empty: Simulation) -> None:
    devices = empty.bindings()
    devices["motors"].forward(10)
    devices["motors"].forward(10)
    devices["leftmotor"].forward(5)
    assert empty.observe().left_queue == (10.0, 10.0, 5.0)
    assert empty.observe().right_queue == (10.0, 10.0)
    empty.advance(150)
    assert empty.observe().left_queue == pytest.approx((5.0, 5.0))
    assert empty.observe().right_queue == pytest.approx((5.0,))
    empty.advance(100)
    assert empty.observe().left_queue == ()
    assert empty.pose.x > 1520.0


def test_the_robot_stops_when_its_queues_run_dry(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(50)
    empty.advance(500)
    resting = empty.pose
    empty.advance(5000)
    assert empty.pose == resting
    assert {(s.x, s.y, s.theta) for s in empty.trajectory() if s.t_ms >= 500} == {resting}


def test_stop_drops_queued_travel(empty: Simulation) -> None:
    devices = empty.bindings()
    devices["motors"].forward(1000)
    empty.advance(100)
    devices["motors"].stop()
    empty.advance(1000)
    assert empty.pose.x == pytest.approx(1510.0)


def _body_overlap(simulation: Simulation) -> float:
    """How far the body disc reaches into the obstacles (0 if clear)."""
    x, y, _ = simulation.pose
    clearance = shapely.distance(
        shapely.union_all([shapely.Polygon(box.corners()) for box in simulation.world.boxes]),
        shapely.Point(x, y),
    )
    return max(0.0, simulation.spec.body_radius - float(clearance))


def test_driving_into_a_box_presses_the_bumper_and_does_not_pass_through() -> None:
    simulation = Simulation(box_ahead_world(gap=200.0))
    bumper = simulation.bindings()["bumper"]
    simulation.bindings()["motors"].forward(600)
    simulation.advance(1900)
    assert not bumper.is_pressed()
    simulation.advance(200)
    assert bumper.is_pressed()
    simulation.advance(5000)
    assert bumper.is_pressed()
    assert simulation.pose.x == pytest.approx(1200.0, abs=1e-6)
    assert _body_overlap(simulation) < 1e-6


def test_the_bumper_follows_the_heading_while_touching() -> None:
    # Touching the box all along (no free travel), only turning: the bumper's cell is set
    # for each pose (its version), not kept from the last pose that touched.
    simulation = Simulation(box_ahead_world(gap=200.0))
    bumper = simulation.bindings()["bumper"]
    face = 1000.0 + 50.0 + 200.0
    pressed = []
    for theta in (0.0, math.pi, 0.0, 0.0, -math.pi, 0.3):
        assert simulation.place(Pose(face - 50.0, 1500.0, theta))
        pressed.append((bumper.is_pressed(), simulation.observe().bumper))
        simulation.advance(10.0)  # (standing still: the same pose, the same answer)
        assert bumper.is_pressed() is pressed[-1][0]
    assert pressed == [(True, True), (False, False), (True, True), (True, True),
                       (False, False), (True, True)]


def test_blocked_wheels_use_up_their_travel_so_the_robot_still_stops() -> None:
    simulation = Simulation(box_ahead_world(gap=10.0))
    simulation.bindings()["motors"].forward(500)
    simulation.advance(5000)
    assert not simulation.observe().moving


def test_backing_away_from_a_box_releases_the_bumper() -> None:
    simulation = Simulation(box_ahead_world(gap=5.0))
    devices = simulation.bindings()
    devices["motors"].forward(20)
    simulation.advance(500)
    assert devices["bumper"].is_pressed()
    devices["motors"].backward(10)
    simulation.advance(500)
    assert not devices["bumper"].is_pressed()
    assert simulation.pose.x == pytest.approx(995.0, abs=1e-6)


def test_turning_in_place_while_touching_is_allowed() -> None:
    simulation = Simulation(box_ahead_world(gap=5.0))
    devices = simulation.bindings()
    devices["motors"].forward(20)
    devices["rightmotor"].backward(75)
    devices["leftmotor"].forward(75)
    simulation.advance(2000)
    assert simulation.pose.theta == pytest.approx(-3 * math.pi / 4)
    assert not devices["bumper"].is_pressed()  # the box is now behind the robot's side


def test_a_slanting_approach_slides_along_a_wall() -> None:
    simulation = Simulation(empty_world(start=Pose(1000.0, 1900.0, math.radians(45)),
                                        walls=wall_world().walls))
    simulation.bindings()["motors"].forward(400)
    simulation.advance(5000)
    x, y, _ = simulation.pose
    assert y == pytest.approx(2000.0 - 50.0, abs=1e-6)
    assert x > 1000.0 + 250.0  # kept moving along the wall


def test_backing_into_a_wall_blocks_without_pressing_the_front_bumper() -> None:
    simulation = Simulation(empty_world(start=Pose(1000.0, 1900.0, -math.pi / 2),
                                        walls=wall_world().walls))
    devices = simulation.bindings()
    devices["motors"].backward(200)
    simulation.advance(3000)
    assert simulation.pose.y == pytest.approx(1950.0, abs=1e-6)
    assert not devices["bumper"].is_pressed()


def test_the_arena_border_keeps_the_robot_in() -> None:
    simulation = Simulation(empty_world(start=Pose(100.0, 1500.0, math.pi)))
    simulation.bindings()["motors"].forward(500)
    simulation.advance(6000)
    assert simulation.pose.x == pytest.approx(50.0, abs=1e-6)
    assert simulation.read_bumper()


def test_queue_travel_is_the_port_the_motors_use(empty: Simulation) -> None:
    empty.queue_travel(Wheel.LEFT, 10.0)
    assert empty.observe().left_queue == (10.0,)
    empty.stop_wheel(Wheel.LEFT)
    assert empty.observe().left_queue == ()


def test_a_port_without_travel_queue_gets_one_queue_travel_call_a_wheel() -> None:
    from lrp.runtime.devices import make_bindings

    class Port:  # only `queue_travel`: the motors fall back to a call per wheel
        def __init__(self) -> None:
            self.calls: list[tuple[Wheel, float]] = []

        def queue_travel(self, wheel: Wheel, travel: float) -> None:
            self.calls.append((wheel, travel))

        read_light = read_bumper = read_range = None  # the sensors bind these, never read

    port = Port()
    devices = make_bindings(port)  # type: ignore[arg-type]  # no sensors: not read here
    devices["motors"].forward(3)
    devices["leftmotor"].backward(2.5)
    assert port.calls == [(Wheel.LEFT, 3.0), (Wheel.RIGHT, 3.0), (Wheel.LEFT, -2.5)]


def test_the_motors_queue_both_wheels_at_once_and_drop_a_zero_travel(empty: Simulation) -> None:
    devices = empty.bindings()
    devices["motors"].forward(3)
    devices["rightmotor"].backward(2.5)
    devices["motors"].forward(0)
    devices["leftmotor"].forward(1e-10)
    assert (empty.observe().left_queue, empty.observe().right_queue) == ((3.0,), (3.0, -2.5))


def test_a_long_substep_cannot_tunnel_through_a_thin_wall() -> None:
    world = empty_world(start=Pose(1000.0, 1900.0, math.pi / 2), walls=wall_world().walls)
    simulation = Simulation(world, dt_ms=1000.0)
    simulation.bindings()["motors"].forward(500)
    simulation.advance(5000)
    assert simulation.pose.y == pytest.approx(1950.0, abs=1e-6)


@pytest.mark.parametrize("name", ["motors", "leftmotor", "rightmotor"])
def test_a_simulations_motors_check_and_queue_as_the_runtime_motors_do(name: str) -> None:
    # A simulation's motors queue in one call (`SimMotor`, `Drive.commands`): the same
    # checks, errors and queued floats as the runtime's `Motor` on the same simulation.
    from lrp.runtime.devices import Motor, make_bindings

    ours, theirs = empty_world_simulation(), empty_world_simulation()
    motor, reference = ours.bindings()[name], make_bindings(theirs)[name]
    assert isinstance(motor, Motor) and repr(motor) == repr(reference) == f"<{name}>"
    for distance in (3, 2.5, -1, 0, 1e-12, -7.25, 10**6, 1e-9, 2e-9):
        for method in ("forward", "backward"):
            getattr(motor, method)(distance)
            getattr(reference, method)(distance)
    assert ours.observe() == theirs.observe()
    for bad in (True, math.nan, math.inf, "3", None, 2j):
        for method in ("forward", "backward"):
            with pytest.raises((TypeError, ValueError)) as caught:
                getattr(motor, method)(bad)
            with pytest.raises(type(caught.value)) as expected:
                getattr(reference, method)(bad)
            assert str(caught.value) == str(expected.value)
    motor.stop()
    reference.stop()
    assert ours.observe() == theirs.observe()


def empty_world_simulation() -> Simulation:
    return Simulation(empty_world())
