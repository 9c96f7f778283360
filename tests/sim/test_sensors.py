"""Sensors: the light spot blends line and floor, the range ray, seeded noise."""

from __future__ import annotations

import bisect
import dataclasses
import math
import random

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from lrp.sim import Box, FloorLine, Pose, SensorNoise, Simulation, World, load_world
from lrp.sim.floor import (
    TILE,
    FloorMap,
    ReadingTable,
    light_at,
    reading_of,
    reading_steps,
    reading_table,
)

from .helpers import empty_world, straight_line_world, wall_world


def _light_at(world: World, sensor_x: float, sensor_y: float, theta: float = 0.0) -> int:
    """The light reading with the sensor's spot centred on (sensor_x, sensor_y)."""
    offset = world.robot.light_offset
    start = Pose(sensor_x - offset * math.cos(theta), sensor_y - offset * math.sin(theta), theta)
    reading: int = Simulation(_with_start(world, start)).bindings()["light"].read()
    return reading


def _with_start(world: World, start: Pose) -> World:
    return dataclasses.replace(world, start=start)


def _exact_reading(world: World, x: float, y: float) -> float:
    """The reading by brute-force geometry: the fraction of the spot that covers the line."""
    spot = shapely.Point(x, y).buffer(world.robot.light_radius, quad_segs=64)
    strokes = shapely.union_all(
        [shapely.LineString(line.path()).buffer(line.width / 2, quad_segs=64)
         for line in world.lines]
    )
    covered = float(spot.intersection(strokes).area / spot.area)
    return world.white + (world.dark - world.white) * covered


def test_light_is_low_on_the_line_high_off_it_and_blended_at_the_edge() -> None:
    world = straight_line_world()
    on_line = _light_at(world, 1500.0, 500.0)
    off_line = _light_at(world, 1500.0, 700.0)
    edge = _light_at(world, 1500.0, 510.0)  # spot centre on the line's edge: half covered
    assert on_line == round(world.dark)
    assert off_line == round(world.white)
    assert edge == pytest.approx((world.white + world.dark) / 2, abs=2)


def test_light_rises_steadily_across_the_edge() -> None:
    world = straight_line_world()
    readings = [_light_at(world, 1500.0, 500.0 + offset) for offset in range(0, 20)]
    assert readings == sorted(readings)
    assert readings[0] < 118 < 138 < readings[-1]


@settings(max_examples=40, deadline=None)
@given(x=st.floats(200.0, 2800.0), offset=st.floats(-25.0, 25.0))
def test_light_matches_the_exact_spot_coverage_of_a_straight_line(x: float, offset: float) -> None:
    world = straight_line_world()
    assert _light_at(world, x, 500.0 + offset) == pytest.approx(
        _exact_reading(world, x, 500.0 + offset), abs=1.0
    )


@settings(max_examples=40, deadline=None)
@given(fraction=st.floats(0.05, 0.95), offset=st.floats(-20.0, 20.0))
def test_light_follows_the_curvy_line_closely(fraction: float, offset: float) -> None:
    world = load_world("line")
    centreline = shapely.LineString(world.lines[0].path())
    point = centreline.interpolate(fraction, normalized=True)
    x, y = point.x, point.y + offset
    assert _light_at(world, x, y) == pytest.approx(_exact_reading(world, x, y), abs=4.0)


def test_light_reads_white_outside_the_arena_grid() -> None:
    simulation = Simulation(straight_line_world())
    assert simulation._floor.brightness(-100.0, 500.0) == simulation.world.white


def test_range_reads_the_distance_from_the_bumper_to_a_wall() -> None:
    world = empty_world(start=Pose(1000.0, 1500.0, math.pi / 2), walls=wall_world().walls)
    simulation = Simulation(world)
    assert simulation.bindings()["range"].read() == pytest.approx(2000.0 - 1500.0 - 50.0)


def test_range_sees_a_rotated_box() -> None:
    box = Box((1800.0, 1500.0), (100.0, 100.0), math.radians(45))
    simulation = Simulation(empty_world(boxes=(box,)))
    expected = 1800.0 - 50.0 * math.sqrt(2) - 1500.0 - 50.0
    assert simulation.bindings()["range"].read() == pytest.approx(expected)


def test_range_is_capped_when_nothing_is_in_reach() -> None:
    simulation = Simulation(empty_world(border=False))
    assert simulation.bindings()["range"].read() == simulation.spec.range_max


def test_range_follows_the_robot_as_it_drives() -> None:
    world = empty_world(start=Pose(1000.0, 1500.0, math.pi / 2), walls=wall_world().walls)
    simulation = Simulation(world)
    devices = simulation.bindings()
    devices["motors"].forward(100)
    simulation.advance(1000)
    assert devices["range"].read() == pytest.approx(350.0)
    devices["motors"].forward(1000)
    simulation.advance(10_000)
    assert devices["range"].read() == pytest.approx(0.0, abs=1e-6)


def test_noise_is_off_by_default() -> None:
    simulation = Simulation(straight_line_world())
    light = simulation.bindings()["light"]
    assert len({light.read() for _ in range(50)}) == 1


def test_noise_perturbs_readings_but_keeps_them_in_range() -> None:
    world = straight_line_world()
    simulation = Simulation(world, noise=SensorNoise(light=20.0, range=5.0), seed=3)
    devices = simulation.bindings()
    readings = [devices["light"].read() for _ in range(200)]
    assert len(set(readings)) > 10
    assert all(isinstance(r, int) and 0 <= r <= 255 for r in readings)
    assert abs(sum(readings) / len(readings) - world.dark) < 12
    ranges = [devices["range"].read() for _ in range(50)]
    assert len(set(ranges)) > 10
    assert all(0 <= r <= simulation.spec.range_max for r in ranges)


@pytest.mark.parametrize("value", [
    0.0, 0.49999999999999994, 0.5, 1.5, 2.5, 20.5, 127.5, 128.5, 128.49999999999997,
    128.50000000000003, 229.99999999999997, 254.5, 255.5, 300.0, -0.5, -3.0, 125.25,
])
def test_a_light_reading_rounds_the_brightness_half_to_even_within_0_to_255(value):
    # The floor's answer pinned to `value`: on the line (dark `value`, white 0), a line wide
    # enough to cover the whole spot, so the brightness is 0 + (value - 0) * 1.0, exactly;
    # and off it, plain floor whose white is `value`.
    on_line = dataclasses.replace(straight_line_world(), white=0.0, dark=value)
    on_line = dataclasses.replace(on_line, lines=(dataclasses.replace(on_line.lines[0],
                                                                      width=200.0),))
    off_line = empty_world(white=value)
    for world in (on_line, off_line):
        simulation = Simulation(world)
        if world is on_line:  # (the spot on the line, wholly covered)
            assert simulation._floor.brightness(*_spot(simulation)) == value
        assert simulation.bindings()["light"].read() == min(255, max(0, round(value)))


def _spot(simulation: Simulation) -> tuple[float, float]:
    x, y, theta = simulation.pose
    offset = simulation.spec.light_offset
    return x + offset * math.cos(theta), y + offset * math.sin(theta)


@pytest.mark.parametrize(("width", "white", "dark", "radius"), [
    (20.0, 230.0, 20.0, 5.0),  # the shipped worlds
    (1.0, 230.0, 20.0, 5.0),  # narrower than the spot: it never covers the stroke
    (3.0, 230.0, 20.0, 5.0),
    (200.0, 0.0, 300.0, 5.0),  # a dark brighter than white, past 255
    (7.3, 240.0, -40.0, 11.0),
])
def test_the_light_steps_read_as_the_floor_formula(width, white, dark, radius):
    # A reading after the robot moved is a step of the edge distance (`reading_steps`, one
    # bisect) instead of the formula (`light_at`, rounded); the same reading everywhere but
    # right at a step, where the formula's own rounding makes it wobble.
    steps = reading_steps(width, white, dark, radius)
    assert steps is not None
    breaks, readings, low = steps
    assert breaks == sorted(breaks) and len(readings) == len(breaks) + 1
    assert readings == sorted(readings, reverse=dark > white)  # whiter away from it

    def formula(edge: float) -> int:
        return reading_of(light_at(edge, width, white, dark - white, radius))

    def stepped(edge: float) -> int:
        return readings[bisect.bisect_right(breaks, edge)]

    rng = random.Random(5)
    for edge in [low, radius - 1e-12, *(rng.uniform(low, radius) for _ in range(20_000))]:
        assert stepped(edge) == formula(edge)
    for at in breaks:  # the floats around each step: one count apart at most, only right at it
        assert formula(at) != formula(math.nextafter(at, -math.inf)) or \
            stepped(at) != formula(at)
        edge = at
        for _ in range(200):
            edge = math.nextafter(edge, -math.inf)
        for _ in range(400):
            edge = math.nextafter(edge, math.inf)
            if low <= edge < radius and stepped(edge) != formula(edge):
                assert abs(stepped(edge) - formula(edge)) == 1
                assert abs(edge - at) < 1e-12


def test_a_simulation_reads_the_light_as_the_rounded_floor_brightness() -> None:
    world = load_world("line")
    simulation = Simulation(world)
    light = simulation.bindings()["light"]
    centreline = shapely.LineString(world.lines[0].path())
    rng = random.Random(11)
    darkened = 0
    for _ in range(1500):
        point = centreline.interpolate(rng.random(), normalized=True)
        x, y = point.x + rng.uniform(-15, 15), point.y + rng.uniform(-15, 15)
        theta = rng.uniform(-math.pi, math.pi)
        offset = simulation.spec.light_offset
        simulation.place(Pose(x - offset * math.cos(theta), y - offset * math.sin(theta), theta))
        expected = reading_of(simulation._floor.brightness(*_spot(simulation)))
        assert light.read() == expected
        darkened += expected < world.white
    assert darkened > 500


def _tabled(table: ReadingTable, edge: float) -> int:
    """A reading looked up in a width's table as the simulation's light sensor does."""
    low, per_mm, direct, (firsts, breaks, readings), _ = table
    number = math.floor((edge - low) * per_mm)
    reading = direct[number]
    if reading < 0:
        reading = readings[bisect.bisect_right(breaks, edge, firsts[number], firsts[number + 1])]
    return reading


@pytest.mark.parametrize(("width", "white", "dark", "radius"), [
    (20.0, 230.0, 20.0, 5.0), (1.0, 230.0, 20.0, 5.0), (3.0, 230.0, 20.0, 5.0),
    (200.0, 0.0, 300.0, 5.0), (7.3, 240.0, -40.0, 11.0), (20.0, 230.0, 20.0, 100.0),
])
def test_the_light_table_reads_as_the_steps(width, white, dark, radius):
    # The table finds the step of an edge without a search where no step falls in its
    # bucket, and searches only that bucket's steps where one does: the same reading as
    # the steps (`readings[bisect_right(breaks, edge)]`) for every edge they hold, at the
    # steps, the bucket boundaries and the ends of the range above all.
    steps = reading_steps(width, white, dark, radius)
    table = reading_table(width, white, dark, radius)
    assert steps is not None
    breaks, readings, low = steps
    assert table[0] == low and table[4] == width
    _, per_mm, direct, _, _ = table
    assert -1 in direct and any(reading >= 0 for reading in direct)  # both ways are taken
    rng = random.Random(9)
    edges = [low, math.nextafter(radius, -math.inf),
             *(rng.uniform(low, radius) for _ in range(20_000))]
    for at in breaks:
        edges += [math.nextafter(at, -math.inf), at, math.nextafter(at, math.inf)]
    for number in range(0, len(direct), 7):  # around where the buckets change
        at = low + number / per_mm
        edges += [math.nextafter(at, -math.inf), at, math.nextafter(at, math.inf)]
    for edge in edges:
        if low <= edge < radius:
            assert _tabled(table, edge) == readings[bisect.bisect_right(breaks, edge)], edge


def test_a_stroke_too_narrow_for_steps_has_a_table_that_holds_for_no_edge():
    low, _, _, _, width = reading_table(1.0, 230.0, 20.0, 0.4)  # (-0.5 < 0.4: it has steps)
    assert low == -0.5 and width == 1.0
    assert reading_steps(2.0, 230.0, 20.0, -1.0) is None  # (an empty edge range)
    low, _, _, _, _ = reading_table(2.0, 230.0, 20.0, -1.0)
    assert low == math.inf  # every edge below it takes the formula


def test_a_cell_of_two_widths_reads_as_the_rounded_floor_brightness() -> None:
    # Two strokes narrower than the spot, of different widths, crossing: cells near the
    # crossing hold both widths at their corners, where the reading takes the nearest
    # node's width (no cell table), and the width matters (the spot reaches past both
    # edges of a stroke).
    world = empty_world(lines=(FloorLine(((100.0, 500.0), (2900.0, 500.0)), width=4.0),
                               FloorLine(((1050.0, 100.0), (1050.0, 2900.0)), width=2.0)),
                        start=Pose(1000.0, 400.0, 0.0))
    simulation = Simulation(world)
    light, floor = simulation.bindings()["light"], simulation._floor
    find, scale = floor.cell_finder(), floor.scale
    rng = random.Random(4)
    mixed = 0
    for _ in range(3000):
        theta = rng.uniform(-math.pi, math.pi)
        x, y = rng.uniform(1040.0, 1060.0), rng.uniform(490.0, 510.0)
        offset = simulation.spec.light_offset
        simulation.place(Pose(x - offset * math.cos(theta), y - offset * math.sin(theta), theta))
        spot_x, spot_y = _spot(simulation)
        expected = reading_of(floor.brightness(spot_x, spot_y))
        assert light.read() == expected
        cell = find(spot_x * scale, spot_y * scale)
        assert cell is not None
        widths, corner = cell[6], cell[7]
        corners = {widths[corner], widths[corner + 1], widths[corner + TILE + 1],
                   widths[corner + TILE + 2]}
        mixed += len(corners) > 1 and expected < world.white
    assert mixed > 100


def test_a_noisy_light_reading_is_the_rounded_brightness_plus_a_draw() -> None:
    # With noise on, a reading is the floor's brightness before rounding (the formula, not
    # the steps) plus a draw from the simulation's generator, rounded: each read draws.
    import numpy as np

    world = load_world("line")
    simulation = Simulation(world, noise=SensorNoise(light=4.0, range=0.0), seed=12)
    light, floor = simulation.bindings()["light"], simulation._floor
    draws = np.random.default_rng(12)
    centreline = shapely.LineString(world.lines[0].path())
    rng = random.Random(8)
    differs = 0
    for _ in range(1000):
        point = centreline.interpolate(rng.random(), normalized=True)
        theta = rng.uniform(-math.pi, math.pi)
        offset = simulation.spec.light_offset
        simulation.place(Pose(point.x + rng.uniform(-15, 15) - offset * math.cos(theta),
                              point.y + rng.uniform(-15, 15) - offset * math.sin(theta), theta))
        brightness = floor.brightness(*_spot(simulation))
        for _ in range(2):  # the second at the same pose, whose reading is kept
            reading = light.read()
            assert reading == reading_of(brightness + draws.normal(0.0, 4.0))
            differs += reading != reading_of(brightness)
        assert simulation.observe().light == reading_of(brightness)  # (draws nothing)
    assert differs > 500


def test_a_map_of_another_resolution_reads_by_division_and_has_no_scale() -> None:
    # (A simulation's map is at 2 mm; the light sensor multiplies by `scale`, the same float
    # as dividing only for a power of two.)
    world = straight_line_world()
    floor = FloorMap(world, 5.0, resolution=3.0)
    assert floor.brightness(1500.0, 500.0) == world.dark  # the spot wholly on the line
    assert world.dark < floor.brightness(1500.0, 507.0) < world.white  # across the edge
    assert floor.brightness(1500.0, 700.0) == world.white
    with pytest.raises(ValueError, match="power-of-two"):
        _ = floor.scale


def test_each_cell_codes_its_width_exactly_when_its_four_corners_hold_one() -> None:
    # The light sensor picks a cell's reading table by the tile's width code for the cell
    # (`FloorMap.cell_lookup`, `cell_tables`): a cell whose four corners hold one width has
    # that width's table, any other has none (the width nearest the spot is read per read).
    world = empty_world(lines=(FloorLine(((100.0, 500.0), (2900.0, 520.0)), width=4.0),
                               FloorLine(((1050.0, 100.0), (1060.0, 2900.0)), width=2.0),
                               FloorLine(((200.0, 200.0), (2000.0, 2100.0)), width=18.0)))
    floor = Simulation(world)._floor
    tables, by_code = floor.reading_tables(), floor.cell_tables()
    get = floor.cell_lookup()[0]
    uniform = mixed = 0
    for key, (edges, widths) in floor._tiles.items():
        cell_tile = get(key)
        assert cell_tile is not None and cell_tile[:2] == (edges, widths)
        codes = cell_tile[2]
        for row in range(TILE):
            for column in range(TILE):
                corner = row * (TILE + 1) + column
                corners = {widths[corner], widths[corner + 1], widths[corner + TILE + 1],
                           widths[corner + TILE + 2]}
                table = by_code[codes[corner]]
                if len(corners) == 1:
                    assert table is tables[widths[corner]]
                    uniform += 1
                else:
                    assert table is None
                    mixed += 1
    assert uniform > 1000 and mixed > 100
