"""Differential-drive kinematics: two wheels, each with a FIFO queue of travel commands.

A command is a signed wheel travel in mm; each wheel works through its queue at the
maximum wheel speed and stands still when it is empty. Motion is integrated exactly (wheel
speeds are piecewise constant, so the robot moves along circular arcs), so the result does not
depend on the physics substep except through how often obstacles are checked.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from math import cos, hypot, sin

from ..runtime.devices import Wheel as Wheel  # re-exported: its home moved to the runtime
from .world import Pose, RobotSpec

_LEFT = Wheel.LEFT

#: Travel (mm) below which a queued command counts as done; absorbs float round-off.
TRAVEL_EPSILON = 1e-9

#: Longest wheel travel (mm) between two obstacle checks, whatever the substep: a body can
#: then sink at most this far into an obstacle before it is pushed back out of the near side.
MAX_PIECE_MM = 2.0

#: Given the position before a motion piece (`x`, `y`) and the unconstrained pose after it
#: (`x`, `y`, `theta`), the allowed pose as a plain ``(x, y, theta)`` tuple; it also sets the
#: drive's `free_travel` for the pose it allows.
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

    `free_travel` is how far (mm) the axle centre may still move before an obstacle could be
    touched (conservative advancement): while a piece of motion moves it less than that, the
    piece needs no geometry and the constraint is not asked. The constraint sets it anew
    whenever it looks at the obstacles; 0 (the start) means "look at once".
    """

    __slots__ = ("wheel_base", "free_travel", "_speed", "_longest_piece", "_left", "_right",
                 "_heading")

    def __init__(self, spec: RobotSpec):
        self.wheel_base = spec.wheel_base
        self.free_travel = 0.0
        self._speed = spec.max_wheel_speed / 1000.0  # mm per ms
        self._longest_piece = MAX_PIECE_MM / self._speed  # ms
        self._left: deque[float] = deque()
        self._right: deque[float] = deque()
        self._heading = (math.nan, math.nan, math.nan)  # a heading, its cos and sin (none yet)

    def _commands(self, wheel: Wheel) -> deque[float]:
        # An identity test, not a dict keyed by the enum: `Enum.__hash__` is Python code.
        return self._left if wheel is _LEFT else self._right

    def queue(self, wheel: Wheel, travel: float) -> None:
        """Append a signed travel (mm; negative drives backwards) to `wheel`'s queue."""
        # A command a step, usually a float already: no abs() or float() calls on that path.
        if type(travel) is not float:
            travel = float(travel)
        if travel > TRAVEL_EPSILON or travel < -TRAVEL_EPSILON:
            (self._left if wheel is _LEFT else self._right).append(travel)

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
        speeds, and into pieces of at most `MAX_PIECE_MM` of travel; a piece that moves the
        centre `free_travel` or more is passed through `constrain` (obstacles), the others
        just use up free travel. Wheels that are blocked still use up their travel, as a
        stalled real wheel would slip. (Called once per substep: written out on plain floats,
        with no objects made per piece.)
        """
        left, right, speed = self._left, self._right, self._speed
        longest, wheel_base = self._longest_piece, self.wheel_base
        free = self.free_travel
        # cos and sin of `theta`, kept from the piece before while the heading stays (driving
        # straight) or is where the last arc ended: the same values, computed once.
        cached, cos_theta, sin_theta = self._heading
        while duration > 0 and (left or right):
            piece = longest if longest < duration else duration
            if left:  # (magnitudes without abs(): the builtin call costs more, same float)
                head_left = left[0]
                size_left = head_left if head_left >= 0 else -head_left
                reach = size_left / speed
                if reach < piece:
                    piece = reach
            if right:
                head_right = right[0]
                size_right = head_right if head_right >= 0 else -head_right
                reach = size_right / speed
                if reach < piece:
                    piece = reach
            travel = speed * piece
            done = travel + TRAVEL_EPSILON
            dl = dr = 0.0
            if left:  # each wheel takes `travel` off its head command (written out: hot loop)
                if size_left <= done:
                    left.popleft()
                    dl = head_left
                else:  # copysign(travel, head): heads are never zero (see `queue`)
                    dl = travel if head_left > 0 else -travel
                    left[0] = head_left - dl
            if right:
                if size_right <= done:
                    right.popleft()
                    dr = head_right
                else:
                    dr = travel if head_right > 0 else -travel
                    right[0] = head_right - dr
            # `arc_xy`, written out: this loop runs once or twice per substep
            if theta != cached:
                cached, cos_theta, sin_theta = theta, cos(theta), sin(theta)
            turn = (dr - dl) / wheel_base
            forward = (dl + dr) / 2
            if -1e-12 < turn < 1e-12:
                moved_x, moved_y, moved_theta = (x + forward * cos_theta,
                                                 y + forward * sin_theta, theta)
            else:
                radius = forward / turn
                heading = theta + turn
                cos_heading, sin_heading = cos(heading), sin(heading)
                moved_x = x + radius * (sin_heading - sin_theta)
                moved_y = y - radius * (cos_heading - cos_theta)
                moved_theta = heading
                cached, cos_theta, sin_theta = heading, cos_heading, sin_heading
            moved = hypot(moved_x - x, moved_y - y)
            if moved < free:  # cannot have reached an obstacle: no geometry
                free -= moved
                x, y, theta = moved_x, moved_y, moved_theta
            else:
                self.free_travel = free
                x, y, theta = constrain(x, y, moved_x, moved_y, moved_theta)
                free = self.free_travel
            duration -= piece
        self.free_travel = free
        self._heading = (cached, cos_theta, sin_theta)
        return x, y, theta
