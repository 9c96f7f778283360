"""The simulator as `lrp edit`'s page sees it: the world as JSON, and robot frames taken
on the run's thread (the simulation is not thread-safe) at most 30 times a second.

It reads the `SimBackend`'s simulation through its public API (`world`, `observe`) and
imports nothing from `lrp.sim` itself; the ui layer gets it as a `SimSource`.
"""

from __future__ import annotations

import time
from typing import Any

from ..runtime.runner import PAUSED, Runner

FRAME_S = 1 / 30


def _points(points: Any) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in points]


def world_json(world: Any) -> dict[str, Any]:
    """The static world for the page's canvas (docs/protocol.md, World)."""
    robot = world.robot
    return {
        "name": world.name, "size": [float(world.size[0]), float(world.size[1])],
        "lines": [{"points": _points(line.points), "width": float(line.width),
                   "closed": bool(line.closed)} for line in world.lines],
        "boxes": [{"center": [float(b.center[0]), float(b.center[1])],
                   "size": [float(b.size[0]), float(b.size[1])], "angle": float(b.angle)}
                  for b in world.boxes],
        "walls": [{"points": _points(w.points), "thickness": float(w.thickness)}
                  for w in world.walls],
        "border": bool(world.border), "white": float(world.white), "dark": float(world.dark),
        "robot": {"body_radius": float(robot.body_radius),
                  "light_offset": float(robot.light_offset),
                  "light_radius": float(robot.light_radius),
                  "range_max": float(robot.range_max)},
    }


class SimFrames:
    """A `lrp.ui.hub.SimSource` over one simulation."""

    def __init__(self, simulation: Any) -> None:
        self.simulation = simulation
        self._world = world_json(simulation.world)
        self._observation = simulation.observe()
        self._taken = time.perf_counter()

    def between_steps(self, runner: Runner) -> None:
        """On the run's thread after each step: take a frame when one is due."""
        now = time.perf_counter()
        if now - self._taken >= FRAME_S or runner.view().status == PAUSED:
            self._observation = self.simulation.observe()
            self._taken = now

    def world(self) -> dict[str, Any]:
        return self._world

    def frame(self) -> dict[str, Any]:
        seen = self._observation
        return {"time_ms": float(seen.time_ms),
                "pose": {"x": float(seen.x), "y": float(seen.y), "theta": float(seen.theta)},
                "sensors": {"light": int(seen.light), "bumper": bool(seen.bumper),
                            "range_mm": float(seen.range_mm)},
                "moving": bool(seen.moving)}
