"""Differential-drive kinematics: two wheels, each with a FIFO queue of travel commands.

A command is a signed wheel travel in mm; each wheel works through its queue at the
maximum wheel speed and stands still when it is empty. Motion is integrated exactly (wheel
speeds are piecewise constant, so the robot moves along circular arcs), so the result does not
depend on the physics substep except through how often obstacles are checked.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from math import copysign, cos, sin

from ..runtime.devices import Wheel as Wheel  # re-exported: its home moved to the runtime
from .world import Pose, RobotSpec

_LEFT = Wheel.LEFT

#: Travel (mm) below which a queued command counts as done; absorbs float round-off.
TRAVEL_EPSILON = 1e-9

#: Longest wheel travel (mm) between two obstacle checks, whatever the substep: a body can
#: then sink at most this far into an obstacle before it is pushed back out of the near side.
MAX_PIECE_MM = 2.0

#: Given the position before a motion piece (`x`, `y`) and the unconstrained pose after it
#: (`x`, `y`, `theta`), the allowed pose as a plain ``(x, y, theta)`` tuple.
Constraint = Callable[[float, float, float, float, float], tuple[float, float, float]]


def arc(pose: Pose, left: float, right: float, wheel_base: float) -> Pose:
    """The pose after the left and right wheels travel `left` and `right` mm at constant speeds."""
    return Pose(*arc_xy(pose.x, pose.y, pose.theta, left, right, wheel_base))


def arc_xy(x: float, y: float, theta: float, left: float, right: float,
           wheel_base: float) -> tuple[float, float, float]:
    """`arc` on plain floats: the per-piece form the simulation integrates with."""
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
    """The two wheel queues of one robot, and the integration of their motion over time.

    Lifecycle: commands are queued (`queue`) by the motor devices at any time; the simulation
    calls `advance` once per physics substep; `clear` drops everything queued.
    """

    __slots__ = ("wheel_base", "_speed", "_longest_piece", "_left", "_right")

    def __init__(self, spec: RobotSpec):
        self.wheel_base = spec.wheel_base
        self._speed = spec.max_wheel_speed / 1000.0  # mm per ms
        self._longest_piece = MAX_PIECE_MM / self._speed  # ms
        self._left: deque[float] = deque()
        self._right: deque[float] = deque()

    def _commands(self, wheel: Wheel) -> deque[float]:
        # An identity test, not a dict keyed by the enum: `Enum.__hash__` is Python code.
        return self._left if wheel is _LEFT else self._right

    def queue(self, wheel: Wheel, travel: float) -> None:
        """Append a signed travel (mm; negative drives backwards) to `wheel`'s queue."""
        if abs(travel) > TRAVEL_EPSILON:
            (self._left if wheel is _LEFT else self._right).append(float(travel))

    def clear(self, wheel: Wheel | None = None) -> None:
        """Drop the queued travel of one wheel, or of both."""
        if wheel is None:
            self._left.clear()
            self._right.clear()
        else:
            self._commands(wheel).clear()

    @property
    def busy(self) -> bool:
        """Whether either wheel still has travel queued."""
        return bool(self._left or self._right)

    def pending(self, wheel: Wheel) -> tuple[float, ...]:
        """The travel still queued for `wheel`, head (partly done) first."""
        return tuple(self._commands(wheel))

    def advance(self, x: float, y: float, theta: float, duration: float,
                constrain: Constraint) -> tuple[float, float, float]:
        """Run the queues for `duration` ms from pose (`x`, `y`, `theta`); the new pose.

        The interval is cut wherever a command finishes, so each piece has constant wheel
        speeds, and into pieces of at most `MAX_PIECE_MM` of travel; each piece is passed
        through `constrain` (obstacles). Wheels that are blocked still use up their travel,
        as a stalled real wheel would slip. (Called once per substep: written out on plain
        floats, with no objects made per piece.)
        """
        left, right, speed = self._left, self._right, self._speed
        longest, wheel_base = self._longest_piece, self.wheel_base
        while duration > 0 and (left or right):
            piece = longest if longest < duration else duration
            if left:
                reach = abs(left[0]) / speed
                if reach < piece:
                    piece = reach
            if right:
                reach = abs(right[0]) / speed
                if reach < piece:
                    piece = reach
            travel = speed * piece
            dl = dr = 0.0
            if left:  # each wheel takes `travel` off its head command (written out: hot loop)
                head = left[0]
                if abs(head) <= travel + TRAVEL_EPSILON:
                    left.popleft()
                    dl = head
                else:
                    dl = copysign(travel, head)
                    left[0] = head - dl
            if right:
                head = right[0]
                if abs(head) <= travel + TRAVEL_EPSILON:
                    right.popleft()
                    dr = head
                else:
                    dr = copysign(travel, head)
                    right[0] = head - dr
            # `arc_xy`, written out: this loop runs once or twice per substep
            turn = (dr - dl) / wheel_base
            forward = (dl + dr) / 2
            if abs(turn) < 1e-12:
                moved_x, moved_y, moved_theta = (x + forward * cos(theta),
                                                 y + forward * sin(theta), theta)
            else:
                radius = forward / turn
                heading = theta + turn
                moved_x = x + radius * (sin(heading) - sin(theta))
                moved_y = y - radius * (cos(heading) - cos(theta))
                moved_theta = heading
            x, y, theta = constrain(x, y, moved_x, moved_y, moved_theta)
            duration -= piece
        return x, y, theta
