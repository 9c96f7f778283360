"""The simulation's motors (`SimMotor`, queueing through `Drive.commands`) are the runtime's
`Motor`s: the same devices under the same names, the same queued travel and the same errors,
and a plain `Motor` on a simulation queues through the same code (`Drive.travel_queue`)."""

from __future__ import annotations

import math

import pytest

from lrp.runtime.devices import Motor, make_bindings
from lrp.sim import Simulation, Wheel
from lrp.sim.devices import SimMotor

from .helpers import empty_world

DISTANCES: list[object] = [1, 1.0, 0, 0.0, -3, 2.5, 1e-10, -1e-10, 2e-9, 10**6, True, "1",
                           None, math.nan, math.inf, -math.inf, 3 + 0j]


def test_a_simulation_binds_the_runtime_devices_with_its_own_motors():
    simulation = Simulation(empty_world())
    ours, plain = simulation.bindings(), make_bindings(simulation)
    assert list(ours) == list(plain)
    for name, device in ours.items():
        if name.endswith("motor") or name == "motors":
            assert type(device) is SimMotor and isinstance(device, Motor)
            assert repr(device) == repr(plain[name])
        else:
            assert type(device) is type(plain[name])


def _outcome(motor: Motor, method: str, distance: object, simulation: Simulation) -> object:
    try:
        getattr(motor, method)(distance)
    except (TypeError, ValueError) as error:
        return type(error), str(error)
    left, right = simulation.observe().left_queue, simulation.observe().right_queue
    simulation.stop_wheel()
    return left, right, [type(travel) for travel in (*left, *right)]


@pytest.mark.parametrize("name", ["motors", "leftmotor", "rightmotor"])
def test_sim_motors_and_plain_motors_queue_alike(name):
    simulation = Simulation(empty_world())
    ours, plain = simulation.bindings()[name], make_bindings(simulation)[name]
    assert type(plain) is Motor
    queued = 0
    for method in ("forward", "backward"):
        for distance in DISTANCES:
            outcome = _outcome(ours, method, distance, simulation)
            assert outcome == _outcome(plain, method, distance, simulation), (method, distance)
            queued += isinstance(outcome, tuple) and len(outcome) == 3 and bool(outcome[2])
    assert queued > 10


def test_the_drive_queues_a_checked_travel_on_any_wheels():
    simulation = Simulation(empty_world())
    drive = simulation._drive
    for wheels in ((), (Wheel.LEFT,), (Wheel.RIGHT, Wheel.LEFT),
                   (Wheel.LEFT, Wheel.LEFT, Wheel.RIGHT)):
        queue = simulation.travel_queue(wheels)
        queue(2.0)
        queue(-1e-12)  # (within the epsilon: no travel)
        forward, backward = drive.commands(wheels, "m")
        forward(1)
        backward(0.5)
        for queued, wheel in ((drive.left, Wheel.LEFT), (drive.right, Wheel.RIGHT)):
            count = wheels.count(wheel)
            assert list(queued) == [travel for travel in (2.0, 1.0, -0.5) for _ in range(count)]
        drive.clear()


@pytest.mark.parametrize("name", ["motors", "rightmotor"])
def test_sim_motors_given_the_same_objects_again_queue_as_plain_motors(name):
    # A `SimMotor` remembers the int it was last given (the same object is the same int):
    # whatever came before, each call queues or fails as a plain `Motor`'s does.
    simulation = Simulation(empty_world())
    ours, plain = simulation.bindings()[name], make_bindings(simulation)[name]
    big = 10**6
    sequence: list[object] = [None, 1, 1, True, 1, True, 1.0, 1, big, big, -3, -3, 0, 0, "1",
                              1, 2, 2.0, 2, math.nan, 2, False, 0]
    for method in ("forward", "backward", "forward"):
        for distance in sequence:
            outcome = _outcome(ours, method, distance, simulation)
            assert outcome == _outcome(plain, method, distance, simulation), (method, distance)
