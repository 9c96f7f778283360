"""The floor map's memory follows what the world contains, not the arena's size, and it gives
the same readings as the dense 2 mm grid it replaced; absurd worlds are refused on load."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import shapely

from lrp.sim import FloorLine, Pose, Simulation, load_world
from lrp.sim.floor import RESOLUTION_MM, TILE, FloorMap, spot_coverage
from lrp.sim.worldfile import WorldError, parse_world

from .helpers import empty_world

BUDGET_BYTES = 100 * 2**20


def map_bytes(floor: FloorMap) -> int:
    """Bytes of node data the map holds (two float64 per node of each tile)."""
    return floor.tiles * (TILE + 1) ** 2 * 2 * 8


def test_an_empty_arena_of_any_size_holds_no_grid():
    world = empty_world(size=(1_000_000.0, 1_000_000.0), start=Pose(500.0, 500.0, 0.0))
    floor = FloorMap(world, 5.0)
    assert floor.tiles == 0
    assert floor.brightness(500_000.0, 500_000.0) == world.white


def test_a_100_m_arena_with_a_50_m_line_stays_well_within_the_budget():
    end = 1000.0 + 50_000.0 / math.sqrt(2)  # a diagonal line: the worst case for tiles
    world = empty_world(size=(100_000.0, 100_000.0), start=Pose(1000.0, 1000.0, math.pi / 4),
                        lines=(FloorLine(((1000.0, 1000.0), (end, end)), width=20.0),))
    floor = FloorMap(world, 5.0)
    assert 0 < map_bytes(floor) < BUDGET_BYTES / 2
    assert floor.brightness(20_000.0, 20_000.0) == pytest.approx(world.dark)
    assert floor.brightness(20_000.0, 20_100.0) == world.white
    simulation = Simulation(world)
    assert simulation.bindings()["light"].read() < world.white


def dense_reference(world, spot_radius: float):
    """The dense grid the map used to be: every node of the arena, computed the same way."""
    columns = int(math.ceil(world.size[0] / RESOLUTION_MM)) + 1
    rows = int(math.ceil(world.size[1] / RESOLUTION_MM)) + 1
    grid_x, grid_y = np.meshgrid(np.arange(columns) * RESOLUTION_MM,
                                 np.arange(rows) * RESOLUTION_MM)
    flat_x, flat_y = grid_x.ravel(), grid_y.ravel()
    far = spot_radius + 2 * RESOLUTION_MM
    edge, width, coverage = (np.full(flat_x.shape, far), np.ones(flat_x.shape),
                             np.zeros(flat_x.shape))
    for line in world.lines:
        centreline = shapely.LineString(line.path())
        band = centreline.buffer(line.width / 2 + far)
        near = np.flatnonzero(shapely.contains_xy(band, flat_x, flat_y))
        distance = shapely.distance(centreline, shapely.points(flat_x[near], flat_y[near]))
        covered = spot_coverage(distance, line.width, spot_radius)
        wins = covered >= coverage[near]
        chosen = near[wins]
        coverage[chosen] = covered[wins]
        edge[chosen] = np.minimum(distance[wins] - line.width / 2, far)
        width[chosen] = line.width
    return edge.reshape(rows, columns), width.reshape(rows, columns)


@pytest.mark.parametrize("name", ["line", "oval"])
def test_readings_are_identical_to_the_dense_grid_on_the_shipped_worlds(name):
    world = load_world(name)
    radius = world.robot.light_radius
    floor = FloorMap(world, radius)
    edge, width = dense_reference(world, radius)
    tiled = np.full(edge.shape, np.nan)
    for key, (edge_item, _) in floor._tiles.items():  # every stored node equals the dense one
        tile_row, tile_column = divmod(key, floor._stride)
        for row in (0, TILE // 2, TILE):
            for column in (0, 7, TILE):
                r, c = tile_row * TILE + row, tile_column * TILE + column
                if r < edge.shape[0] and c < edge.shape[1]:
                    tiled[r, c] = edge_item[row * (TILE + 1) + column]
                    assert tiled[r, c] == edge[r, c]
    rng = random.Random(7)
    points = [(rng.uniform(-20, world.size[0] + 20), rng.uniform(-20, world.size[1] + 20))
              for _ in range(2000)]
    for line in world.lines:
        path = line.path()
        points += [(x + rng.uniform(-15, 15), y + rng.uniform(-15, 15))
                   for x, y in (path[rng.randrange(len(path))] for _ in range(3000))]
    darkened = 0
    for x, y in points:
        expected = _dense_brightness(world, radius, edge, width, x, y)
        assert floor.brightness(x, y) == expected
        darkened += expected < world.white
    assert darkened > 1000  # the comparison covers the lines, not just bare floor


def _dense_brightness(world, radius, edge, width, x, y):
    u, v = x / RESOLUTION_MM, y / RESOLUTION_MM
    column, row = math.floor(u), math.floor(v)
    if not (0 <= column < edge.shape[1] - 1 and 0 <= row < edge.shape[0] - 1):
        return float(world.white)
    fu, fv = u - column, v - row
    bottom = edge[row, column] * (1 - fu) + edge[row, column + 1] * fu
    top = edge[row + 1, column] * (1 - fu) + edge[row + 1, column + 1] * fu
    distance = float(bottom * (1 - fv) + top * fv)
    if distance >= radius:
        return float(world.white)
    stroke = float(width[row + round(fv), column + round(fu)])

    def disc(offset: float) -> float:
        if offset <= -1.0:
            return 0.0
        if offset >= 1.0:
            return 1.0
        return (math.acos(-offset) + offset * math.sqrt(1.0 - offset * offset)) / math.pi

    covered = disc(-distance / radius) - disc((-distance - stroke) / radius)
    return world.white + (world.dark - world.white) * covered


ARENA = "[arena]\nsize = [{size}, {size}]\n{lines}[robot]\nstart = {{ x = 500, y = 500 }}\n"


@pytest.mark.parametrize(("size", "lines", "message"), [
    ("1e9", "", "big.toml: arena.size[0]: 1e+09 mm is more than the limit of 1000000 mm (1 km)"),
    ("100000", "[[lines]]\npoints = [[0, 0], [90000, 90000], [0, 90000]]\n",
     "big.toml: lines: 217.279 m of line in all is more than the limit of 100 m"),
    ("100000", "[[lines]]\npoints = [[0, 0], [900, 900]]\nwidth = 1e6\n",
     "big.toml: lines[0].width: 1e+06 mm is more than the limit of 200 mm"),
])
def test_absurd_worlds_are_refused_naming_the_field_and_the_limit(size, lines, message):
    with pytest.raises(WorldError) as caught:
        parse_world(ARENA.format(size=size, lines=lines), "big.toml")
    assert str(caught.value) == message


def test_an_absurd_light_spot_is_refused():
    text = ARENA.format(size=100000, lines="").replace(
        "start = { x = 500, y = 500 }", "start = { x = 5e4, y = 5e4 }\nbody_radius = 1e9\n"
        "light_radius = 1e8")
    with pytest.raises(WorldError, match=r"robot\.light_radius: 1e\+08 mm is more than the "
                                         r"limit of 100 mm"):
        parse_world(text, "big.toml")
