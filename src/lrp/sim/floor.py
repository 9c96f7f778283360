"""The floor's light field: what the ground-pointing light sensor sees at each point.

Built once per world and spot size, on a regular grid, so that a sensor reading during a run
is a bilinear lookup instead of geometry.
"""

from __future__ import annotations

import functools
import math
import struct
from array import array
from bisect import bisect_left
from collections.abc import Callable
from math import floor
from typing import Any

import numpy as np
import shapely

from .world import FloorLine, Point, Pose, World

#: Grid spacing of the precomputed distance field, mm. Distance to a straight edge is linear,
#: so bilinear interpolation of it is exact away from the centreline.
RESOLUTION_MM = 2.0
#: Cells per side of a tile of the grid (tiles exist only near lines): a power of two.
_TILE_BITS = 5
TILE = 1 << _TILE_BITS
_TILE_MASK = TILE - 1
_TILE_NODES = TILE + 1  # nodes per side of a tile: neighbours share their border nodes


def spot_coverage(distance: np.ndarray, line_width: float, spot_radius: float) -> np.ndarray:
    """Fraction of a circular spot covered by a straight stroke, given spot-to-centreline distance.

    Exact for a straight stroke of `line_width`; for curves whose radius is large compared
    with the spot, it is a close approximation.
    """
    half = line_width / 2
    covered: np.ndarray = _disc_below(half - distance, spot_radius) - _disc_below(
        -half - distance, spot_radius
    )
    return covered


def _disc_below(offset: np.ndarray, radius: float) -> np.ndarray:
    """Fraction of a disc of `radius` on one side of a chord at signed `offset` from its centre."""
    s = np.clip(offset / radius, -1.0, 1.0)
    fraction: np.ndarray = (np.arccos(-s) + s * np.sqrt(1.0 - s * s)) / math.pi
    return fraction


def _disc_fraction(offset: float) -> float:
    """`_disc_below` for one value, `offset` in spot radii (the per-reading fast path)."""
    if offset <= -1.0:
        return 0.0
    if offset >= 1.0:
        return 1.0
    return (math.acos(-offset) + offset * math.sqrt(1.0 - offset * offset)) / math.pi


def light_at(edge: float, width: float, white: float, contrast: float, radius: float) -> float:
    """The brightness (before rounding) a spot of `radius` sees at signed distance `edge` from
    the near edge of a straight stroke of `width` (negative inside it): the floor map's
    formula (`FloorMap.reader`), for `edge` below `radius`."""
    covered = _disc_fraction(-edge / radius)
    far_side = (-edge - width) / radius
    if far_side > -1.0:  # the spot also reaches past the stroke's other edge
        covered -= _disc_fraction(far_side)
    return white + contrast * covered


def reading_of(light: float) -> int:
    """A light sensor's reading of brightness `light`: rounded half to even, within 0..255."""
    return min(255, max(0, round(light)))


_SIGN = 1 << 63


def _ordinal(value: float) -> int:
    """An integer that orders floats as they compare (adjacent floats: adjacent integers)."""
    bits: int = struct.unpack("<Q", struct.pack("<d", value))[0]
    return -(bits - _SIGN) if bits & _SIGN else bits


def _of_ordinal(ordinal: int) -> float:
    bits = ordinal if ordinal >= 0 else -ordinal | _SIGN
    value: float = struct.unpack("<d", struct.pack("<Q", bits))[0]
    return value


#: A stroke width's readings as a step function of the edge distance: the edges at which the
#: reading changes (sorted), the reading below the first and from each on, and the lowest
#: edge it holds for (``readings[bisect_right(breaks, edge)]`` for `edge` in [low, radius)).
ReadingSteps = tuple[list[float], list[int], float]


@functools.lru_cache(maxsize=64)
def reading_steps(width: float, white: float, dark: float, radius: float) -> ReadingSteps | None:
    """The light readings of a spot of `radius` near a straight stroke of `width`, as steps.

    A reading is the floor map's brightness (`light_at`) rounded (`reading_of`). From the
    stroke's centreline out (edge -width/2 up to `radius`) the covered fraction only falls,
    so the reading is monotone and changes at most 256 times: a light reading after the
    robot moved is then one `bisect` (in C) instead of the formula's float arithmetic,
    `acos` and `sqrt`. The breakpoints are found on the formula itself, by bisection over
    the floats between: each is the first float found with a reading past the one before.
    So the steps read as the formula does except right at a breakpoint, where its rounding
    makes it wobble (49, 50, 49, 50 over neighbouring floats, within about 1e-13 mm) and
    the steps do not: there they may read one count apart from it. None when the edge
    range is empty. Memoised: the same for every map with that width, floor and spot.
    """
    contrast = dark - white
    low, high = -width / 2, radius  # the edges held: [low, high)
    if not low < high:
        return None

    def reading(ordinal: int) -> int:
        return reading_of(light_at(_of_ordinal(ordinal), width, white, contrast, radius))

    first, last = _ordinal(low), _ordinal(high) - 1
    found: list[tuple[int, int]] = []  # (an ordinal, its reading, unlike the float's before)
    at_first, at_last = reading(first), reading(last)
    pending = [(first, at_first, last, at_last)]
    while pending:  # ranges whose ends read differently: split them down to neighbours
        start, at_start, end, at_end = pending.pop()
        if end == start + 1:
            found.append((end, at_end))
            continue
        middle = (start + end) // 2
        at_middle = reading(middle)
        if at_middle != at_start:
            pending.append((start, at_start, middle, at_middle))
        if at_middle != at_end:
            pending.append((middle, at_middle, end, at_end))
    found.sort()
    rising = at_last > at_first
    breaks: list[float] = []
    readings = [at_first]
    for ordinal, value in found:  # the wobbles left out: only steps onwards count
        if (value > readings[-1]) if rising else (value < readings[-1]):
            breaks.append(_of_ordinal(ordinal))
            readings.append(value)
    return breaks, readings, low


#: How many buckets of edge distance a `reading_table` splits a width's range into.
_BUCKETS = 4096

#: A stroke width's rounded readings as a table of the edge distance: ``(low, per_mm,
#: direct, (firsts, breaks, readings), width)``. An edge in [low, radius) falls in bucket
#: ``b = floor((edge - low) * per_mm)``; ``direct[b]`` is its reading when no step of
#: `reading_steps` falls in that bucket, else -1, and then the reading is
#: ``readings[bisect_right(breaks, edge, firsts[b], firsts[b + 1])]``.
ReadingTable = tuple[float, float, list[int], tuple[list[int], list[float], list[int]], float]


@functools.lru_cache(maxsize=64)
def reading_table(width: float, white: float, dark: float, radius: float) -> ReadingTable:
    """`reading_steps` as a table that needs no search but in the few buckets where the
    reading changes: ``readings[bisect_right(breaks, edge)]``, the same for every edge.

    The bucket of an edge only grows with it (a subtraction and a product by a positive
    constant, each rounded, then floor), so the steps in buckets before an edge's are
    below it and those in buckets after it above: the search is within its own bucket's
    steps, and none when it holds none (`direct`). A width whose steps are None gets a
    table that holds for no edge (`low` is infinite)."""
    steps = reading_steps(width, white, dark, radius)
    if steps is None:
        return (math.inf, 1.0, [], ([], [], [0]), width)
    breaks, readings, low = steps
    per_mm = _BUCKETS / (radius - low)

    def bucket(edge: float) -> int:
        return floor((edge - low) * per_mm)

    last = bucket(math.nextafter(radius, -math.inf))  # the bucket of the highest edge held
    of_breaks = [bucket(edge) for edge in breaks]
    firsts = [bisect_left(of_breaks, number) for number in range(last + 2)]
    direct = [readings[firsts[number]] if firsts[number] == firsts[number + 1] else -1
              for number in range(last + 1)]
    return (low, per_mm, direct, (firsts, breaks, readings), width)


#: A grid cell as `FloorMap.cell_finder` finds it: its corner (column, row, as floats), the
#: edge distances at its four corners (e00, e01 along the row, e10, e11 above), its tile's
#: widths and the index of its corner in them.
Cell = tuple[float, float, float, float, float, float, "array[float]", int]

#: A tile of the map: its nodes' edge distances and stroke widths, row by row.
Tile = tuple["array[float]", "array[float]"]

#: A tile for a reader that picks a cell's reading table once per cell (`FloorMap.cell_lookup`):
#: the tile's two node arrays and, per node, the code of the stroke width of the cell whose
#: lower left corner it is when that cell's four corners hold one width (0 when they do not:
#: then the width is the nearest node's, read by read); `FloorMap.cell_tables` turns a code
#: into that width's reading table.
CellTile = tuple["array[float]", "array[float]", bytes]


class FloorMap:
    """Brightness (0..255, before rounding) of the floor as seen through the light sensor's spot.

    ``brightness(x, y)`` is the reading for a spot centred on floor point (`x`, `y`) mm (a
    `reader`, for one thread at a time; a simulation makes its own).

    Precomputed per grid node: the distance from the node to the nearest line's edge
    (negative inside the line) and that line's width. A reading interpolates the edge
    distance and turns it into spot coverage with the straight-stroke formula. Outside the
    arena the floor is white; where lines cross, the one covering more of the spot wins.

    The grid is stored in square tiles of `TILE` cells, and only the tiles that some line's
    band reaches exist: memory follows the length of the lines, not the arena's area (a
    missing tile is plain white floor). Tiles share their border nodes, so a cell's four
    corners are always in one tile and a reading is one dictionary lookup plus the same
    bilinear interpolation, on the same node values, as a dense grid would give.
    """

    #: The reading for a spot centred on floor point (`x`, `y`) mm, before rounding.
    brightness: Callable[[float, float], float]

    def __init__(self, world: World, spot_radius: float, resolution: float = RESOLUTION_MM):
        self.resolution = resolution
        self.spot_radius = spot_radius
        self.white = float(world.white)
        self.dark = float(world.dark)
        width, height = world.size
        self._columns = int(math.ceil(width / resolution)) + 1
        self._rows = int(math.ceil(height / resolution)) + 1
        self._stride = self._columns // TILE + 1
        self._last_column, self._last_row = self._columns - 1, self._rows - 1
        # Per tile key: its edge-distance and line-width nodes, row after row (`array` rather
        # than numpy: indexing one is several times cheaper than ndarray.item).
        self._tiles: dict[int, Tile] = {}
        self._tables: dict[float, ReadingTable] | None = None
        # The same tiles with their cells' width codes (`CellTile`), and the codes: 1, 2, ...
        # in the order the widths were met (at most 255; a width met later gets code 0).
        self._cell_tiles: dict[int, CellTile] = {}
        self._width_codes: dict[float, int] = {}
        self._compute(world)
        self.brightness = self.reader()

    @property
    def tiles(self) -> int:
        """How many tiles the map holds (each (TILE+1)² nodes of two float64)."""
        return len(self._tiles)

    def _compute(self, world: World) -> None:
        # Beyond the spot radius an edge no longer matters; this "far" value reads as white
        # and interpolates correctly against the computed band around each line.
        far = self.spot_radius + 2 * self.resolution
        bands = []
        for line in world.lines:
            centreline = shapely.LineString(line.path())
            band = centreline.buffer(line.width / 2 + far)
            shapely.prepare(band)
            bands.append((line, centreline, band, line.width / 2 + far))
        offsets = np.arange(TILE + 1) * self.resolution
        for key in sorted(self._touched(bands)):
            tile_row, tile_column = divmod(key, self._stride)
            grid_x, grid_y = np.meshgrid(offsets + tile_column * TILE * self.resolution,
                                         offsets + tile_row * TILE * self.resolution)
            flat_x, flat_y = grid_x.ravel(), grid_y.ravel()
            edge = np.full(flat_x.shape, far)
            line_width = np.ones(flat_x.shape)
            coverage = np.zeros(flat_x.shape)
            touched = False
            for line, centreline, band, _ in bands:
                near = np.flatnonzero(shapely.contains_xy(band, flat_x, flat_y))
                if not len(near):
                    continue
                touched = True
                distance = shapely.distance(centreline, shapely.points(flat_x[near], flat_y[near]))
                covered = spot_coverage(distance, line.width, self.spot_radius)
                wins = covered >= coverage[near]
                chosen = near[wins]
                coverage[chosen] = covered[wins]
                edge[chosen] = np.minimum(distance[wins] - line.width / 2, far)
                line_width[chosen] = line.width
            if touched:
                tile = (array("d", edge.tobytes()), array("d", line_width.tobytes()))
                self._tiles[key] = tile
                self._cell_tiles[key] = (*tile, self._cell_codes(line_width))

    def _cell_codes(self, line_width: np.ndarray) -> bytes:
        """`CellTile`'s width codes of a tile's nodes (their widths, row after row)."""
        nodes = line_width.reshape(TILE + 1, TILE + 1)
        corner = nodes[:-1, :-1]
        uniform = ((corner == nodes[:-1, 1:]) & (corner == nodes[1:, :-1])
                   & (corner == nodes[1:, 1:]))
        codes = np.zeros((TILE + 1, TILE + 1), dtype=np.uint8)
        cells = codes[:-1, :-1]  # (a view: the top row and right column are no cell's corner)
        for width in np.unique(corner[uniform]).tolist():
            code = self._width_codes.setdefault(width, len(self._width_codes) + 1)
            if code <= 255:
                cells[uniform & (corner == width)] = code
        return codes.tobytes()

    def _touched(self, bands: list[tuple[FloorLine, Any, Any, float]]) -> set[int]:
        """Keys of the tiles (inside the arena) that a line's band may reach: the tiles
        around points sampled along each centreline at half a tile's spacing."""
        tile_mm = TILE * self.resolution
        last_row, last_column = (self._rows - 2) // TILE, (self._columns - 2) // TILE
        found: set[int] = set()
        for _, centreline, _, band_reach in bands:
            reach = band_reach + tile_mm / 2
            samples = shapely.get_coordinates(shapely.segmentize(centreline, tile_mm / 2))
            for x, y in samples:
                low_column = max(int((x - reach) // tile_mm), 0)
                high_column = min(int((x + reach) // tile_mm), last_column)
                low_row = max(int((y - reach) // tile_mm), 0)
                high_row = min(int((y + reach) // tile_mm), last_row)
                for row in range(low_row, high_row + 1):
                    found.update(range(row * self._stride + low_column,
                                       row * self._stride + high_column + 1))
        return found

    def cell_finder(self) -> Callable[[float, float], Cell | None]:
        """The lookup of a grid cell, for a reader (`reader`, the simulation's light sensor):
        ``find(u, v)`` for a grid position (a coordinate / `resolution`) is the cell it is
        in, as a `Cell`, or None where the floor is plain white (outside the arena, or in
        a tile no line reaches). A reader keeps the cell it found and reads it again while
        the spot stays in it, which it does when ``0.0 <= u - cell_u < 1.0`` and the same
        for v (the difference is exact inside the cell, and out of [0, 1) outside it)."""
        tiles_get, stride = self._tiles.get, self._stride
        last_column, last_row = float(self._last_column), float(self._last_row)

        def find(u: float, v: float) -> Cell | None:
            # floor(u) < n exactly when u < n for an integer n; NaN and infinities read white
            if u >= 0.0 and u < last_column and v >= 0.0 and v < last_row:
                column = floor(u)  # (`int` is the same for u >= 0, and a few times slower)
                row = floor(v)
                tile = tiles_get((row >> _TILE_BITS) * stride + (column >> _TILE_BITS))
                if tile is not None:
                    edges = tile[0]
                    corner = (row & _TILE_MASK) * _TILE_NODES + (column & _TILE_MASK)
                    above = corner + _TILE_NODES
                    return (float(column), float(row), edges[corner], edges[corner + 1],
                            edges[above], edges[above + 1], tile[1], corner)
            return None

        return find

    def cell_lookup(self) -> tuple[Callable[[int], CellTile | None], int, float, float]:
        """What `cell_finder`'s ``find`` looks cells up with, for a reader that writes the
        lookup out (the simulation's light sensor): the ``get`` of the tiles as `CellTile`s
        (by ``(row >> _TILE_BITS) * stride + (column >> _TILE_BITS)``), the stride, and the
        last column and row (as floats) below which a grid position is inside the arena."""
        return (self._cell_tiles.get, self._stride, float(self._last_column),
                float(self._last_row))

    def cell_tables(self) -> list[ReadingTable | None]:
        """The reading table of each width code of `cell_lookup`'s tiles, by code (None for
        code 0: the cell's corners hold more than one width)."""
        tables = self.reading_tables()
        by_code: list[ReadingTable | None] = [None] * (len(self._width_codes) + 1)
        for width, code in self._width_codes.items():
            by_code[code] = tables[width]
        return by_code[:256]

    @property
    def scale(self) -> float:
        """1 / `resolution`, by which a written-out reader (the simulation's light sensor)
        multiplies a coordinate to give its grid position: the same float as dividing, for
        the resolution is a power of two (or ValueError)."""
        if math.frexp(self.resolution)[0] != 0.5:
            raise ValueError(f"a written-out reader needs a power-of-two resolution, "
                             f"not {self.resolution!r} mm")
        return 1.0 / self.resolution

    def reading_tables(self) -> dict[float, ReadingTable]:
        """`reading_table` for every stroke width a node of the map holds (the placeholder
        width of the nodes no line reaches included), for a reader that rounds the reading
        (the simulation's light sensor). Built on first use, then kept."""
        if self._tables is None:
            widths: set[float] = set()
            for _, tile_widths in self._tiles.values():
                widths.update(tile_widths)
            self._tables = {width: reading_table(width, self.white, self.dark, self.spot_radius)
                            for width in widths}
        return self._tables

    def reader(self) -> Callable[[float, float], float]:
        """A `brightness` function of one's own: each simulation reads through its own, since
        a reader keeps the last cell it read (and the map is shared between simulations,
        which may run in other threads).

        It keeps the four corner values of the last cell it read (`cell_finder`): a robot
        moves its spot about 1 mm a step, so the next reading is often in the same 2 mm
        cell, and then needs no tile lookup or indexing (the same node values, so the same
        floats). The brightness is `light_at` of the interpolated edge distance."""
        find = self.cell_finder()
        resolution = self.resolution
        # x / resolution, as a product when that is the same float (a power of two)
        scale = 1.0 / resolution if math.frexp(resolution)[0] == 0.5 else None
        white, dark, radius = self.white, self.dark, self.spot_radius
        contrast = dark - white
        # The last cell read (a `Cell`): its corner (as floats), its four edge distances,
        # its tile's widths and the index of its corner in them.
        cell_u = cell_v = math.inf  # (none yet: u - inf is never in [0, 1))
        e00 = e01 = e10 = e11 = 0.0
        widths = array("d")
        corner = 0

        def brightness(x: float, y: float) -> float:
            """The reading for a spot centred on floor point (`x`, `y`) mm, before rounding."""
            nonlocal cell_u, cell_v, e00, e01, e10, e11, widths, corner
            if scale is None:
                u = x / resolution
                v = y / resolution
            else:
                u = x * scale
                v = y * scale
            fu = u - cell_u  # (exact inside the cell: u - column)
            fv = v - cell_v
            if not (fu >= 0.0 and fu < 1.0 and fv >= 0.0 and fv < 1.0):  # another cell
                found = find(u, v)
                if found is None:
                    return white
                cell_u, cell_v, e00, e01, e10, e11, widths, corner = found
                fu = u - cell_u
                fv = v - cell_v
            gu = 1.0 - fu
            bottom = e00 * gu + e01 * fu
            top = e10 * gu + e11 * fu
            edge = bottom * (1.0 - fv) + top * fv
            if edge >= radius:
                return white
            # the width at the nearest node: `round` of a fraction in [0, 1) is 1 above a half
            width = widths[corner + (_TILE_NODES if fv > 0.5 else 0) + (fu > 0.5)]
            return light_at(edge, width, white, contrast, radius)

        return brightness


def floor_map(world: World, spot_radius: float) -> FloorMap:
    """The (shared, read-only) floor map of `world` for a spot of `spot_radius`."""
    return _floor_map(world.size, world.lines, world.white, world.dark, spot_radius)


@functools.lru_cache(maxsize=8)
def _floor_map(
    size: Point, lines: tuple[FloorLine, ...], white: float, dark: float, spot_radius: float
) -> FloorMap:
    """Memoised on exactly what the floor depends on: building a map takes a noticeable
    fraction of a second, and maps are never written to, so sharing cannot couple two runs."""
    world = World(name="floor", size=size, start=Pose(0.0, 0.0, 0.0), lines=lines,
                  white=white, dark=dark)
    return FloorMap(world, spot_radius)
