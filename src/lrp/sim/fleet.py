"""Several robots in one world (``lrp sim-node --robots N``): one `Simulation` each, and
robot-to-robot contact, since each simulation only knows its world's obstacles.

Robots are discs of the world's robot size. After every physics step, robots that overlap
are pushed apart along the line between their centres; a robot touching another in front
has its bumper pressed, and another robot ahead shortens its range reading.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..runtime.devices import Pose
from .simulation import CONTACT_TOLERANCE, Simulation
from .world import World
from .worldfile import load_world

#: Gap (mm) between two robots' rims at the start.
START_GAP = 40.0


class Fleet:
    """`count` robots in `world`: robot 0 at the world's start, the others behind it (or
    beside it where that is blocked)."""

    def __init__(self, world: World | str, count: int, *, dt_ms: float = 10.0,
                 trajectory_limit: int | None = 360_000) -> None:
        if count < 1:
            raise ValueError(f"a fleet has at least one robot, got {count}")
        self.world = world if isinstance(world, World) else load_world(world)
        self.dt_ms = dt_ms
        self.radius = self.world.robot.body_radius
        self.robots: list[Simulation] = []
        for start in self._starts(count):
            self.robots.append(Simulation(replace(self.world, start=start), dt_ms=dt_ms,
                                          trajectory_limit=trajectory_limit))

    def _starts(self, count: int) -> list[Pose]:
        start = self.world.start
        pitch = 2 * self.radius + START_GAP
        back = (-math.cos(start.theta), -math.sin(start.theta))
        side = (-math.sin(start.theta), math.cos(start.theta))
        candidates = [Pose(start.x + back[0] * pitch * k, start.y + back[1] * pitch * k,
                           start.theta) for k in range(1, 4 * count)]
        for row in range(1, 4 * count):
            for sign in (1, -1):
                candidates.append(Pose(start.x + side[0] * pitch * row * sign,
                                       start.y + side[1] * pitch * row * sign, start.theta))
        candidates.sort(key=lambda pose: math.hypot(pose.x - start.x, pose.y - start.y))
        chosen = [start]
        for pose in candidates:
            if len(chosen) == count:
                break
            apart = all(math.hypot(pose.x - p.x, pose.y - p.y) >= 2 * self.radius for p in chosen)
            if apart and self._fits(pose):
                chosen.append(pose)
        if len(chosen) < count:
            raise ValueError(f"no room for {count} robots in world '{self.world.name}'")
        return chosen

    def _fits(self, pose: Pose) -> bool:
        width, height = self.world.size
        if not (self.radius <= pose.x <= width - self.radius
                and self.radius <= pose.y <= height - self.radius):
            return False
        probe = Simulation(replace(self.world, start=pose), dt_ms=self.dt_ms)
        return probe.clearance() > 2 * CONTACT_TOLERANCE

    @property
    def time_ms(self) -> float:
        return self.robots[0].time_ms

    def advance(self, ms: float) -> None:
        """Move every robot on by `ms`, in physics steps, resolving robot contacts."""
        target = self.time_ms + ms
        while self.time_ms + 1e-9 < target:
            step = min(self.dt_ms, target - self.time_ms)
            for robot in self.robots:
                robot.advance(step)
            self._separate()

    def _separate(self) -> None:
        robots = self.robots
        for i, a in enumerate(robots):
            for b in robots[i + 1:]:
                dx, dy = b.pose.x - a.pose.x, b.pose.y - a.pose.y
                distance = math.hypot(dx, dy)
                overlap = 2 * self.radius - distance
                if overlap <= 0:
                    continue
                ux, uy = (dx / distance, dy / distance) if distance > 1e-9 else (1.0, 0.0)
                half = overlap / 2 + 1e-6
                a.place(Pose(a.pose.x - ux * half, a.pose.y - uy * half, a.pose.theta))
                b.place(Pose(b.pose.x + ux * half, b.pose.y + uy * half, b.pose.theta))

    def bumper(self, index: int) -> bool:
        """The robot's bumper: its world's obstacles, or another robot touching it in front."""
        robot = self.robots[index]
        if robot.read_bumper():
            return True
        x, y, theta = robot.pose
        half_angle = robot.spec.bumper_half_angle
        for other in self._others(index):
            dx, dy = other.pose.x - x, other.pose.y - y
            if math.hypot(dx, dy) > 2 * self.radius + CONTACT_TOLERANCE + 1e-6:
                continue
            bearing = (math.atan2(dy, dx) - theta + math.pi) % (2 * math.pi) - math.pi
            if abs(bearing) <= half_angle:
                return True
        return False

    def range(self, index: int) -> float:
        """The robot's range reading, shortened by another robot ahead."""
        robot = self.robots[index]
        distance = robot.read_range()
        x, y, theta = robot.pose
        fx, fy = x + self.radius * math.cos(theta), y + self.radius * math.sin(theta)
        cx, cy = math.cos(theta), math.sin(theta)
        for other in self._others(index):
            ox, oy = other.pose.x - fx, other.pose.y - fy
            along = ox * cx + oy * cy
            across_sq = ox * ox + oy * oy - along * along
            if along <= 0 or across_sq > self.radius ** 2:
                continue
            hit = along - math.sqrt(self.radius ** 2 - across_sq)
            distance = min(distance, max(0.0, hit))
        return distance

    def _others(self, index: int) -> list[Simulation]:
        return [robot for k, robot in enumerate(self.robots) if k != index]
