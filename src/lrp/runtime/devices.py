"""Host bindings for LRP action code: the motors, sensors and pose probe of a robot.

These are the objects a program's Python blocks see as ``motors``, ``leftmotor``,
``rightmotor``, ``light``, ``bumper``, ``range`` and ``robot``. Each talks to the robot through
the small `RobotPort` protocol, which the simulator (`lrp.sim`) implements and a bridge to real
hardware can implement too. Standard library only: importing it loads no numpy or shapely.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from enum import Enum
from typing import Any, NamedTuple, Protocol


class Wheel(Enum):
    """Which wheel a command is for."""

    LEFT = "left"
    RIGHT = "right"


class Pose(NamedTuple):
    """Where the robot is: axle centre (`x`, `y`) in mm, heading `theta` in radians (CCW from +x).

    A named tuple rather than a dataclass because the simulator makes one per physics
    substep; it is just as immutable.
    """

    x: float
    y: float
    theta: float


class RobotPort(Protocol):
    """What the devices need from a robot (the simulator, or a fake in tests)."""

    def queue_travel(self, wheel: Wheel, travel: float) -> None:
        """Queue a signed travel (mm) on one wheel."""

    def stop_wheel(self, wheel: Wheel) -> None:
        """Drop the travel queued on one wheel."""

    def read_light(self) -> int:
        """The light sensor reading, 0..255."""

    def read_bumper(self) -> bool:
        """Whether the front bumper is pressed."""

    def read_range(self) -> float:
        """Distance (mm) to the nearest obstacle ahead, capped at the sensor's range."""

    @property
    def pose(self) -> Pose:
        """The robot's current pose."""


def _distance(value: object, device: str, method: str) -> float:
    """Validate a travel argument: a finite real number of millimetres (a command a step:
    plain ints and floats take the short way, the message is built only for an error)."""
    kind = type(value)
    if kind is not float and kind is not int and (
            isinstance(value, bool) or not isinstance(value, int | float)):
        raise TypeError(f"{device}.{method}: expected a distance in mm, got {value!r}")
    distance = float(value)  # type: ignore[arg-type]  # checked above
    if not math.isfinite(distance):
        raise ValueError(f"{device}.{method}: distance must be finite, got {value!r}")
    return distance


def _each_wheel(queue_travel: Callable[[Wheel, float], None],
                wheels: tuple[Wheel, ...]) -> Callable[[float], None]:
    """Queue one travel on each of `wheels`, through the port's `queue_travel`."""

    def queue(travel: float) -> None:
        for wheel in wheels:
            queue_travel(wheel, travel)

    return queue


class Motor:
    """One wheel, or both (``motors``): ``forward(d)`` and ``backward(d)`` queue d mm of travel.

    Commands queue up (one FIFO queue per wheel) and run at the maximum wheel speed, so a
    command takes time, as on a real robot; a negative distance drives the other way.
    ``stop()`` drops whatever is queued.

    A port may also offer ``travel_queue(wheels)``: a function of one float that queues that
    travel on each of `wheels` at once (the simulator's does, since a program drives a motor
    every step); otherwise the motor calls ``queue_travel`` once a wheel.
    """

    __slots__ = ("_port", "_wheels", "_name", "_queue")

    def __init__(self, port: RobotPort, wheels: tuple[Wheel, ...], name: str) -> None:
        self._port = port
        self._wheels = wheels
        self._name = name
        # a command a step: one call queues it on all the motor's wheels
        travel_queue = getattr(port, "travel_queue", None)
        self._queue: Callable[[float], None] = (
            travel_queue(wheels) if travel_queue is not None
            else _each_wheel(port.queue_travel, wheels))

    def forward(self, distance: float) -> None:
        """Queue `distance` mm of forward travel."""
        # A command a step: a plain int or a finite float is checked here without a call
        # (x - x is 0 only for finite x); anything else takes `_distance`'s way.
        kind = type(distance)
        if kind is int:
            travel = float(distance)
        elif kind is float and distance - distance == 0.0:
            travel = distance
        else:
            travel = _distance(distance, self._name, "forward")
        self._queue(travel)

    def backward(self, distance: float) -> None:
        """Queue `distance` mm of backward travel."""
        kind = type(distance)  # as in `forward`
        if kind is int:
            travel = float(distance)
        elif kind is float and distance - distance == 0.0:
            travel = distance
        else:
            travel = _distance(distance, self._name, "backward")
        self._queue(-travel)

    def stop(self) -> None:
        """Drop all travel queued on this motor's wheel(s); the robot stops at once."""
        for wheel in self._wheels:
            self._port.stop_wheel(wheel)

    def __repr__(self) -> str:
        return f"<{self._name}>"


class LightSensor:
    """The ground-pointing light sensor: ``read()`` is 0..255, low on the dark line.

    ``read`` is the port's own ``read_light``, bound when the sensor is made: a program
    reads its sensors every step, and a wrapper method would add a call to each read.
    """

    __slots__ = ("read",)

    #: The brightness of the floor under the sensor's spot, 0 (black) .. 255 (white).
    read: Callable[[], int]

    def __init__(self, port: RobotPort) -> None:
        self.read = port.read_light

    def __repr__(self) -> str:
        return "<light>"


class Bumper:
    """The front bumper: ``is_pressed()`` is True while the front of the robot touches something
    (the port's ``read_bumper``, bound when the bumper is made)."""

    __slots__ = ("is_pressed",)

    #: Whether the bumper is in contact with an obstacle.
    is_pressed: Callable[[], bool]

    def __init__(self, port: RobotPort) -> None:
        self.is_pressed = port.read_bumper

    def __repr__(self) -> str:
        return "<bumper>"


class RangeSensor:
    """A forward-pointing ranger: ``read()`` is the distance (mm) from the bumper to what is ahead
    (the port's ``read_range``, bound when the sensor is made).

    Its ray starts at the front of the body, so it reads 0 when the bumper touches.
    """

    __slots__ = ("read",)

    #: Distance to the nearest obstacle along the heading, capped at the maximum range.
    read: Callable[[], float]

    def __init__(self, port: RobotPort) -> None:
        self.read = port.read_range

    def __repr__(self) -> str:
        return "<range>"


class RobotProbe:
    """The robot's pose, for debugging: ``robot.x``, ``robot.y`` (mm), ``robot.theta`` (rad)."""

    __slots__ = ("_port",)

    def __init__(self, port: RobotPort) -> None:
        self._port = port

    @property
    def x(self) -> float:
        """Axle centre x, mm."""
        return self._port.pose.x

    @property
    def y(self) -> float:
        """Axle centre y, mm."""
        return self._port.pose.y

    @property
    def theta(self) -> float:
        """Heading, radians counter-clockwise from +x (not wrapped)."""
        return self._port.pose.theta

    @property
    def pose(self) -> Pose:
        """The whole pose as ``(x, y, theta)``."""
        return self._port.pose

    def __repr__(self) -> str:
        x, y, theta = self._port.pose
        return f"<robot x={x:.1f} y={y:.1f} theta={theta:.3f}>"


def make_bindings(port: RobotPort, motor: Callable[..., Motor] = Motor) -> dict[str, Any]:
    """Fresh device objects bound to `port`, keyed by the names LRP programs use; the motors
    are made by `motor` (called as `Motor` is: port, wheels, name)."""
    return {
        "motors": motor(port, (Wheel.LEFT, Wheel.RIGHT), "motors"),
        "leftmotor": motor(port, (Wheel.LEFT,), "leftmotor"),
        "rightmotor": motor(port, (Wheel.RIGHT,), "rightmotor"),
        "light": LightSensor(port),
        "bumper": Bumper(port),
        "range": RangeSensor(port),
        "robot": RobotProbe(port),
    }
