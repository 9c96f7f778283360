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

from ..runtime.devices import Wheel as Wheel  # re-exported: its home moved to the runtime
from .world import Pose, RobotSpec

#: Travel (mm) below which a queued command counts as done; absorbs float round-off.
TRAVEL_EPSILON = 1e-9

#: Longest wheel travel (mm) between two obstacle checks, whatever the substep: a body can
#: then sink at most this far into an obstacle before it is pushed back out of the near side.
MAX_PIECE_MM = 2.0

#: Given the pose before and the unconstrained pose after a motion segment, the allowed pose.
Constraint = Callable[[Pose, Pose], Pose]


def arc(pose: Pose, left: float, right: float, wheel_base: float) -> Pose:
    """The pose after the left and right wheels travel `left` and `right` mm at constant speeds."""
    x, y, theta = pose
    turn = (right - left) / wheel_base
    forward = (left + right) / 2
    if abs(turn) < 1e-12:
        return Pose(x + forward * math.cos(theta), y + forward * math.sin(theta), theta)
    radius = forward / turn
    heading = theta + turn
    return Pose(
        x + radius * (math.sin(heading) - math.sin(theta)),
        y - radius * (math.cos(heading) - math.cos(theta)),
        heading,
    )


class Drive:
    """The two wheel queues of one robot, and the integration of their motion over time.

    Lifecycle: commands are queued (`queue`) by the motor devices at any time; the simulation
    calls `advance` once per physics substep; `clear` drops everything queued.
    """

    def __init__(self, spec: RobotSpec):
        self.wheel_base = spec.wheel_base
        self._speed = spec.max_wheel_speed / 1000.0  # mm per ms
        self._longest_piece = MAX_PIECE_MM / self._speed  # ms
        self._queues: dict[Wheel, deque[float]] = {Wheel.LEFT: deque(), Wheel.RIGHT: deque()}
        self._left = self._queues[Wheel.LEFT]
        self._right = self._queues[Wheel.RIGHT]

    def queue(self, wheel: Wheel, travel: float) -> None:
        """Append a signed travel (mm; negative drives backwards) to `wheel`'s queue."""
        if abs(travel) > TRAVEL_EPSILON:
            self._queues[wheel].append(float(travel))

    def clear(self, wheel: Wheel | None = None) -> None:
        """Drop the queued travel of one wheel, or of both."""
        for key, commands in self._queues.items():
            if wheel is None or wheel is key:
                commands.clear()

    @property
    def busy(self) -> bool:
        """Whether either wheel still has travel queued."""
        return bool(self._left or self._right)

    def pending(self, wheel: Wheel) -> tuple[float, ...]:
        """The travel still queued for `wheel`, head (partly done) first."""
        return tuple(self._queues[wheel])

    def advance(self, pose: Pose, duration: float, constrain: Constraint) -> Pose:
        """Run the queues for `duration` ms from `pose`; returns the new pose.

        The interval is cut wherever a command finishes, so each piece has constant wheel
        speeds, and into pieces of at most `MAX_PIECE_MM` of travel; each piece is passed
        through `constrain` (obstacles). Wheels that are blocked still use up their travel,
        as a stalled real wheel would slip.
        """
        left, right, speed = self._left, self._right, self._speed
        while duration > 0 and (left or right):
            piece = min(duration, self._longest_piece)
            if left:
                piece = min(piece, abs(left[0]) / speed)
            if right:
                piece = min(piece, abs(right[0]) / speed)
            travel = speed * piece
            dl = _consume(left, travel)
            dr = _consume(right, travel)
            pose = constrain(pose, arc(pose, dl, dr, self.wheel_base))
            duration -= piece
        return pose


def _consume(commands: deque[float], travel: float) -> float:
    """Take up to `travel` mm from the head command; returns the signed distance driven."""
    if not commands:
        return 0.0
    head = commands[0]
    if abs(head) <= travel + TRAVEL_EPSILON:
        commands.popleft()
        return head
    step = math.copysign(travel, head)
    commands[0] = head - step
    return step
