"""Differential-drive kinematics: two wheels, each with a FIFO queue of travel commands.

A command is a signed wheel travel in mm; each wheel works through its queue at the
maximum wheel speed and stands still when it is empty. Motion is integrated exactly (wheel
speeds are piecewise constant, so the robot moves along circular arcs), so the result does not
depend on the physics substep except through how often obstacles are checked.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from math import cos, sin

from ..runtime.devices import Wheel as Wheel  # re-exported: its home moved to the runtime
from ..runtime.devices import _distance
from .world import Pose, RobotSpec

_LEFT = Wheel.LEFT

#: Travel (mm) below which a queued command counts as done; absorbs float round-off.
TRAVEL_EPSILON = 1e-9

#: What a motor command's int cache holds before its first int (`Drive.commands`).
_NO_INT = object()

#: Longest wheel travel (mm) between two obstacle checks, whatever the substep: a body can
#: then sink at most this far into an obstacle before it is pushed back out of the near side.
MAX_PIECE_MM = 2.0


def arc(pose: Pose, left: float, right: float, wheel_base: float) -> Pose:
    """The pose after the left and right wheels travel `left` and `right` mm at constant speeds."""
    return Pose(*arc_xy(pose.x, pose.y, pose.theta, left, right, wheel_base))


def arc_xy(x: float, y: float, theta: float, left: float, right: float,
           wheel_base: float) -> tuple[float, float, float]:
    """`arc` on plain floats (`Simulation.advance` integrates each piece so, written out)."""
    turn = (right - left) / wheel_base
    forward = (left + right) / 2
    if abs(turn) < 1e-12:
        return (x + forward * cos(theta), y + forward * sin(theta), theta)
    radius = forward / turn
    heading = theta + turn
    return (x + radius * (sin(heading) - sin(theta)),
            y - radius * (cos(heading) - cos(theta)),
            heading)


class Drive:
    """The two wheel queues of one robot: what the motors queue, what the simulation drives.

    Lifecycle: commands are queued (`queue`) by the motor devices at any time; the simulation
    works through them (`Simulation.advance`, which integrates the motion piece by piece: at
    `speed` mm per ms per wheel, pieces of at most `longest_piece` ms); `clear` drops
    everything queued. `left` and `right` are the queues themselves, signed travel in mm,
    head (partly done) first; a head is never within `TRAVEL_EPSILON` of zero.
    """

    __slots__ = ("wheel_base", "speed", "longest_piece", "left", "right")

    def __init__(self, spec: RobotSpec):
        self.wheel_base = spec.wheel_base
        self.speed = spec.max_wheel_speed / 1000.0  # mm per ms
        self.longest_piece = MAX_PIECE_MM / self.speed  # ms
        self.left: deque[float] = deque()
        self.right: deque[float] = deque()

    def _commands(self, wheel: Wheel) -> deque[float]:
        # An identity test, not a dict keyed by the enum: `Enum.__hash__` is Python code.
        return self.left if wheel is _LEFT else self.right

    def queue(self, wheel: Wheel, travel: float) -> None:
        """Append a signed travel (mm; negative drives backwards) to `wheel`'s queue."""
        # A command a step, usually a float already: no abs() or float() calls on that path.
        if type(travel) is not float:
            travel = float(travel)
        if travel > TRAVEL_EPSILON or travel < -TRAVEL_EPSILON:
            (self.left if wheel is _LEFT else self.right).append(travel)

    def travel_queue(self, wheels: tuple[Wheel, ...]) -> Callable[[float], None]:
        """A function that queues one signed travel (mm, a float already checked) on each
        of `wheels`: the queueing of `commands` (its ``forward``, whose checks such a travel
        passes), for a plain `Motor` on a port that offers this hook."""
        return self.commands(wheels, "motor")[0]

    def commands(self, wheels: tuple[Wheel, ...],
                 name: str) -> tuple[Callable[[float], None], Callable[[float], None]]:
        """A motor's ``forward(d)`` and ``backward(d)`` for `wheels` (`name` is the device's,
        for errors): `Motor.forward` and `Motor.backward` with the queueing written in, the
        same checks, errors and queued floats in one Python call instead of two, since a
        program drives a motor every step."""
        appends = [self._commands(wheel).append for wheel in wheels]
        second: Callable[[float], None] | None = None
        if len(appends) == 1:
            first = appends[0]
        elif len(appends) == 2:
            first, second = appends
        else:  # (no motor of the simulation's has no wheel or more than two)

            def first(travel: float) -> None:
                for append in appends:
                    append(travel)

        # The int each command was last given and its travel: a program usually passes the
        # same int object every step (``motors.forward(step)``), and the same object is the
        # same int, so its check and conversion are an identity test (`is` never mistakes
        # True for 1: they are different objects). Only an int that queues is kept (not 0,
        # whose travel is none), so the kept one's travel is queued with no test. Until a
        # first int, they hold an object no program can pass.
        forward_int: object = _NO_INT
        forward_travel = 0.0
        backward_int: object = _NO_INT
        backward_travel = 0.0

        def forward(distance: float) -> None:
            nonlocal forward_int, forward_travel
            if distance is forward_int:
                first(forward_travel)
                if second is not None:
                    second(forward_travel)
                return
            kind = type(distance)  # as `Motor.forward`
            if kind is int:
                travel = float(distance)
                if distance:
                    forward_int, forward_travel = distance, travel
            elif kind is float and distance - distance == 0.0:
                travel = distance
            else:
                travel = _distance(distance, name, "forward")
            if travel > TRAVEL_EPSILON or travel < -TRAVEL_EPSILON:
                first(travel)
                if second is not None:
                    second(travel)

        def backward(distance: float) -> None:
            nonlocal backward_int, backward_travel
            if distance is backward_int:
                first(backward_travel)
                if second is not None:
                    second(backward_travel)
                return
            kind = type(distance)  # as `Motor.backward`
            if kind is int:
                travel = -float(distance)
                if distance:
                    backward_int, backward_travel = distance, travel
            elif kind is float and distance - distance == 0.0:
                travel = -distance
            else:
                travel = -_distance(distance, name, "backward")
            if travel > TRAVEL_EPSILON or travel < -TRAVEL_EPSILON:
                first(travel)
                if second is not None:
                    second(travel)

        return forward, backward

    def clear(self, wheel: Wheel | None = None) -> None:
        """Drop the queued travel of one wheel, or of both."""
        if wheel is None:
            self.left.clear()
            self.right.clear()
        else:
            self._commands(wheel).clear()

    @property
    def busy(self) -> bool:
        """Whether either wheel still has travel queued."""
        return bool(self.left or self.right)

    def pending(self, wheel: Wheel) -> tuple[float, ...]:
        """The travel still queued for `wheel`, head (partly done) first."""
        return tuple(self._commands(wheel))
