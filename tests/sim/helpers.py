"""Small worlds built in code, for the simulator tests."""

from __future__ import annotations

import dataclasses
from typing import Any

from lrp.sim import Box, FloorLine, Pose, Sample, Simulation, Wall, World


def empty_world(**changes: Any) -> World:
    """A 3 m x 3 m arena with nothing in it; the robot in the middle, facing +x."""
    world = World(name="empty", size=(3000.0, 3000.0), start=Pose(1500.0, 1500.0, 0.0))
    return dataclasses.replace(world, **changes)


def straight_line_world() -> World:
    """A horizontal 20 mm line at y = 500 from x = 100 to 2900."""
    return empty_world(
        lines=(FloorLine(((100.0, 500.0), (2900.0, 500.0)), width=20.0),),
        start=Pose(1000.0, 500.0, 0.0),
    )


def box_ahead_world(gap: float = 200.0) -> World:
    """A 100 mm box whose near face is `gap` mm ahead of the front of the robot's body."""
    start = Pose(1000.0, 1500.0, 0.0)
    face = start.x + 50.0 + gap
    return empty_world(start=start, boxes=(Box((face + 50.0, 1500.0), (100.0, 100.0)),))


def wall_world() -> World:
    """A horizontal wall whose lower face is at y = 2000."""
    return empty_world(walls=(Wall(((500.0, 2005.0), (2500.0, 2005.0)), thickness=10.0),))


def edge_follow(simulation: Simulation, steps: int) -> tuple[tuple[Sample, ...], list[int]]:
    """A scripted controller that follows the line's edge (and backs off when bumped);
    returns the trajectory and the light readings."""
    devices = simulation.bindings()
    readings = []
    for _ in range(steps):
        reading = devices["light"].read()
        readings.append(reading)
        if devices["bumper"].is_pressed():
            devices["motors"].backward(1)
        elif reading < 128:
            devices["leftmotor"].forward(1)
        else:
            devices["rightmotor"].forward(1)
        simulation.clock.advance(10)
    return simulation.trajectory(), readings
