"""The frozen world model of the simulator: arena, floor lines, obstacles, robot geometry.

A `World` is a plain value, built by `lrp.sim.worldfile.load_world` from a TOML file; the
precomputed views a run needs (light field, obstacle geometry) are derived from it elsewhere.
All lengths are millimetres, angles radians, brightness 0..255.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..runtime.devices import Pose as Pose  # re-exported: its home moved to the runtime

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class FloorLine:
    """A dark stroke painted on the floor along a polyline, `width` mm wide."""

    points: tuple[Point, ...]
    width: float = 20.0
    closed: bool = False

    def path(self) -> tuple[Point, ...]:
        """The polyline's vertices, with the first repeated at the end if the line is closed."""
        return self.points + (self.points[0],) if self.closed else self.points


def rounded(points: tuple[Point, ...], closed: bool, rounds: int = 4) -> tuple[Point, ...]:
    """Round the corners of a polyline by Chaikin's corner cutting, `rounds` times.

    The result approximates the quadratic B-spline whose control polygon is `points`; an
    open line keeps its end points (and its end directions). Each round doubles the vertices.
    """
    current = np.asarray(points, dtype=float)
    for _ in range(rounds):
        following = np.roll(current, -1, axis=0) if closed else current[1:]
        leading = current if closed else current[:-1]
        cut = np.empty((2 * len(leading), 2))
        cut[0::2] = 0.75 * leading + 0.25 * following
        cut[1::2] = 0.25 * leading + 0.75 * following
        current = cut if closed else np.vstack([current[:1], cut[1:-1], current[-1:]])
    return tuple((float(x), float(y)) for x, y in current)


@dataclass(frozen=True, slots=True)
class Box:
    """A solid rectangular obstacle: centre, size (width along x, height along y), rotation."""

    center: Point
    size: Point
    angle: float = 0.0  # radians, counter-clockwise

    def corners(self) -> tuple[Point, ...]:
        """The four corners, counter-clockwise."""
        cx, cy = self.center
        hw, hh = self.size[0] / 2, self.size[1] / 2
        c, s = math.cos(self.angle), math.sin(self.angle)
        local = ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
        return tuple((cx + c * u - s * v, cy + s * u + c * v) for u, v in local)


@dataclass(frozen=True, slots=True)
class Wall:
    """A solid wall along a polyline, `thickness` mm thick (centred on the polyline)."""

    points: tuple[Point, ...]
    thickness: float = 10.0


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """Geometry and limits of the simulated differential-drive robot.

    The default wheel base, 200/pi mm, makes ``rightmotor.backward(100);
    leftmotor.forward(100)`` an in-place turn of exactly 180 degrees, which the paper's
    bump-turn manoeuvre relies on. The body is a disc; the bumper covers the front half
    of its rim (`bumper_half_angle` either side of the heading).
    """

    wheel_base: float = 200.0 / math.pi
    max_wheel_speed: float = 100.0  # mm/s per wheel
    body_radius: float = 50.0
    light_offset: float = 40.0  # light sensor spot centre, mm ahead of the axle centre
    light_radius: float = 5.0  # radius of the sensor's circular spot on the floor
    range_max: float = 1000.0  # range sensor cap, mm (measured from the front of the body)
    bumper_half_angle: float = math.pi / 2


@dataclass(frozen=True, slots=True)
class World:
    """Everything static about a simulated world; `source` names the file it came from."""

    name: str
    size: Point
    start: Pose
    lines: tuple[FloorLine, ...] = ()
    boxes: tuple[Box, ...] = ()
    walls: tuple[Wall, ...] = ()
    border: bool = True
    white: float = 230.0
    dark: float = 20.0
    robot: RobotSpec = field(default_factory=RobotSpec)
    description: str = ""
    source: str | None = None
