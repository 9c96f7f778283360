"""The obstacle queries on plain floats (`lrp.sim.segments`) give the floats shapely gives:
nearest point and distance exactly (GEOS's formulas, its order, its exact inside test), the
range ray to within rounding of its hit point."""

from __future__ import annotations

import itertools
import math

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from lrp.sim import Box, Wall, World, load_world
from lrp.sim.obstacles import ObstacleMap

from .helpers import box_ahead_world, empty_world, wall_world

WORLDS: dict[str, World] = {
    "line": load_world("line"),
    "maze": load_world("maze"),
    "oval": load_world("oval"),
    "rotated boxes": empty_world(boxes=(Box((1800.0, 1500.0), (100.0, 100.0), math.radians(45)),
                                        Box((700.0, 900.0), (300.0, 50.0), 0.3))),
    "wall": wall_world(),
    "box ahead": box_ahead_world(),
    "bent wall, no border": empty_world(
        walls=(Wall(((100.0, 100.0), (900.0, 700.0), (1500.0, 200.0)), thickness=30.0),),
        border=False),
}
MAPS = {name: ObstacleMap(world) for name, world in WORLDS.items()}
#: Closer than this (mm), a point counts as on an obstacle (`ObstacleMap.push_out` gives up).
ON_THE_BOUNDARY = 1e-9


def shapely_nearest(geometry: object, x: float, y: float) -> tuple[float, float, float]:
    line = shapely.shortest_line(geometry, shapely.Point(x, y))
    (px, py), (qx, qy) = line.coords
    return (px, py, math.hypot(qx - px, qy - py))


def shapely_ray(geometry: object, x: float, y: float, theta: float, length: float) -> float:
    if length <= 0:
        return max(length, 0.0)
    end = (x + length * math.cos(theta), y + length * math.sin(theta))
    segment = shapely.LineString([(x, y), end])
    if not shapely.intersects(geometry, segment):
        return length
    hit = shapely.intersection(segment, geometry)
    return min(float(shapely.distance(shapely.Point(x, y), hit)), length)


def points_near_the_boundaries(obstacles: ObstacleMap, fraction: float, offset: float,
                               ) -> list[tuple[float, float]]:
    """Points along every boundary segment and `offset` mm off it, and its ends."""
    points = []
    for polygon in shapely.get_parts(obstacles.geometry):
        for ring in (polygon.exterior, *polygon.interiors):
            coords = list(ring.coords)
            for (ax, ay), (bx, by) in itertools.pairwise(coords):
                x, y = ax + fraction * (bx - ax), ay + fraction * (by - ay)
                points += [(x + offset, y), (x, y + offset), (x, y), (ax, ay)]
    return points


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(WORLDS)), fraction=st.floats(0.0, 1.0),
       offset=st.floats(-60.0, 60.0) | st.sampled_from([0.0, 1e-12, -1e-12, 50.0, -0.5]))
def test_nearest_and_distance_are_shapely_s_near_every_boundary(
        name: str, fraction: float, offset: float) -> None:
    obstacles = MAPS[name]
    for x, y in points_near_the_boundaries(obstacles, fraction, offset):
        expected = float(shapely.distance(obstacles.geometry, shapely.Point(x, y)))
        if expected < ON_THE_BOUNDARY:
            # Within rounding of a boundary GEOS decides inside or outside with double-double
            # arithmetic, this module exactly; both put the point on the obstacle.
            assert obstacles.clearance(x, y) < ON_THE_BOUNDARY
            assert obstacles.nearest(x, y)[2] < ON_THE_BOUNDARY
            continue
        assert obstacles.nearest(x, y) == shapely_nearest(obstacles.geometry, x, y)
        assert obstacles.clearance(x, y) == expected


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(sorted(WORLDS)), u=st.floats(-0.05, 1.05), v=st.floats(-0.05, 1.05),
       theta=st.floats(-math.pi, math.pi), length=st.sampled_from([1000.0, 300.0, 20.0, 0.0]))
def test_queries_at_random_poses_match_shapely(name: str, u: float, v: float, theta: float,
                                               length: float) -> None:
    obstacles = MAPS[name]
    width, height = WORLDS[name].size
    x, y = u * width, v * height
    clearance = float(shapely.distance(obstacles.geometry, shapely.Point(x, y)))
    if clearance < ON_THE_BOUNDARY:  # on a boundary: see the test above; shapely's ray is nan
        assert obstacles.clearance(x, y) < ON_THE_BOUNDARY
        return
    assert obstacles.nearest(x, y) == shapely_nearest(obstacles.geometry, x, y)
    assert obstacles.clearance(x, y) == clearance
    expected = shapely_ray(obstacles.geometry, x, y, theta, length)
    assert obstacles.ray(x, y, theta, length) == pytest.approx(expected, abs=1e-9)


def shapely_push_out(geometry: object, x: float, y: float,
                     radius: float) -> tuple[float, ...] | None:
    """`ObstacleMap.push_out`'s projections, with every query asked of shapely."""
    px, py, distance = shapely_nearest(geometry, x, y)
    for _ in range(4):
        if distance >= radius - 1e-6:
            return (x, y, px, py, distance)
        if distance < 1e-9:
            return None
        scale = radius / distance
        x, y = px + (x - px) * scale, py + (y - py) * scale
        if shapely.distance(geometry, shapely.Point(x, y)) >= radius - 1e-6:
            return (x, y, px, py, radius)
        px, py, distance = shapely_nearest(geometry, x, y)
    return None


@settings(max_examples=150, deadline=None)
@given(name=st.sampled_from(sorted(WORLDS)), u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0),
       radius=st.sampled_from([50.0, 5.0, 120.0]))
def test_push_out_moves_a_disc_exactly_as_with_shapely(name: str, u: float, v: float,
                                                        radius: float) -> None:
    obstacles = MAPS[name]
    width, height = WORLDS[name].size
    x, y = u * width, v * height
    contact = obstacles.push_out(x, y, radius)
    expected = shapely_push_out(obstacles.geometry, x, y, radius)
    assert (None if contact is None else tuple(contact)) == expected


def test_a_world_without_obstacles_answers_without_geometry() -> None:
    obstacles = ObstacleMap(empty_world(border=False))
    assert obstacles.clearance(10.0, 10.0) == math.inf
    assert math.isnan(obstacles.nearest(10.0, 10.0)[0])
    assert obstacles.ray(10.0, 10.0, 0.0, 500.0) == 500.0


def test_a_huge_arena_keeps_its_grid_small() -> None:
    world = World(name="huge", size=(1_000_000.0, 1_000_000.0), start=load_world("line").start)
    obstacles = ObstacleMap(world)
    x, y = 400_000.0, 3_000.0
    assert obstacles.nearest(x, y) == shapely_nearest(obstacles.geometry, x, y)
    assert obstacles.ray(x, y, -math.pi / 2, 5000.0) == pytest.approx(3000.0)
