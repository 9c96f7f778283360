"""Solid geometry of a world: boxes, walls and the arena border as one shapely shape.

Answers the three questions the physics and the sensors ask: how far is the nearest obstacle,
where is it (for contact normals and the bumper), and how far does a ray travel before hitting
one. shapely builds the shape once per world; the questions, asked every step, are answered
on plain floats by `lrp.sim.segments`, with the same results.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import shapely
from shapely.geometry.base import BaseGeometry

from .segments import SegmentIndex
from .world import Box, Point, Pose, Wall, World

#: Thickness of the walls generated around the arena when `border` is on, mm.
BORDER_THICKNESS = 20.0


class Contact(NamedTuple):
    """A disc centre (`x`, `y`), its nearest obstacle point (`px`, `py`) and their `distance`."""

    x: float
    y: float
    px: float
    py: float
    distance: float


def obstacle_shapes(world: World) -> list[BaseGeometry]:
    """One shapely polygon per solid thing in `world`, in file order, border walls last."""
    shapes: list[BaseGeometry] = [shapely.Polygon(box.corners()) for box in world.boxes]
    for wall in world.walls:
        shapes.append(shapely.LineString(wall.points).buffer(wall.thickness / 2, cap_style="flat"))
    if world.border:
        width, height = world.size
        t = BORDER_THICKNESS
        shapes += [
            shapely.box(-t, -t, width + t, 0.0),
            shapely.box(-t, height, width + t, height + t),
            shapely.box(-t, 0.0, 0.0, height),
            shapely.box(width, 0.0, width + t, height),
        ]
    return shapes


class ObstacleMap:
    """Distance, nearest-point and ray queries against all of a world's obstacles."""

    def __init__(self, world: World):
        self.shapes = tuple(obstacle_shapes(world))
        self.empty = not self.shapes
        self.geometry = shapely.union_all(self.shapes) if self.shapes else shapely.Polygon()
        shapely.prepare(self.geometry)
        self._index: SegmentIndex | None = None
        if not self.empty:
            xmin, ymin, xmax, ymax = (float(v) for v in shapely.bounds(self.geometry))
            width, height = world.size
            margin = BORDER_THICKNESS
            self._index = SegmentIndex(self.geometry, (
                min(xmin, 0.0) - margin, min(ymin, 0.0) - margin,
                max(xmax, width) + margin, max(ymax, height) + margin))

    def clearance(self, x: float, y: float) -> float:
        """Distance from (`x`, `y`) to the nearest obstacle (0 inside one, inf if none)."""
        if self._index is None:
            return math.inf
        return self._index.distance(x, y)

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        """The obstacle point nearest to (`x`, `y`) and its distance, as ``(px, py, distance)``."""
        if self._index is None:
            return (math.nan, math.nan, math.inf)
        return self._index.nearest(x, y)

    def ray(self, x: float, y: float, theta: float, length: float) -> float:
        """How far a ray from (`x`, `y`) along `theta` gets before an obstacle, at most `length`."""
        if self._index is None or length <= 0:
            return max(length, 0.0)
        end_x, end_y = x + length * math.cos(theta), y + length * math.sin(theta)
        hit = self._index.ray(x, y, end_x, end_y)
        return length if hit is None else min(hit, length)

    def push_out(self, x: float, y: float, radius: float) -> Contact | None:
        """Move a disc of `radius` at (`x`, `y`) the least distance so it does not overlap.

        Returns the corrected centre with its nearest obstacle point, or None if a few
        projections could not free it (a corner it does not fit into); the caller then keeps
        the previous position.
        """
        px, py, distance = self.nearest(x, y)
        for _ in range(4):
            if distance >= radius - 1e-6:
                return Contact(x, y, px, py, distance)
            if distance < 1e-9:
                return None
            scale = radius / distance
            x, y = px + (x - px) * scale, py + (y - py) * scale
            # Usually one obstacle is involved, and a cheap check confirms the disc is free.
            if self.clearance(x, y) >= radius - 1e-6:
                return Contact(x, y, px, py, radius)
            px, py, distance = self.nearest(x, y)
        return None


def obstacle_map(world: World) -> ObstacleMap:
    """The shared, read-only obstacle map of `world`."""
    return _obstacle_map(world.size, world.boxes, world.walls, world.border)


@functools.lru_cache(maxsize=8)
def _obstacle_map(
    size: Point, boxes: tuple[Box, ...], walls: tuple[Wall, ...], border: bool
) -> ObstacleMap:
    """Memoised on exactly what the obstacles depend on (maps are never written to)."""
    world = World(name="obstacles", size=size, start=Pose(0.0, 0.0, 0.0), boxes=boxes,
                  walls=walls, border=border)
    return ObstacleMap(world)
