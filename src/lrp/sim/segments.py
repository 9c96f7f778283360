"""The per-step geometry of obstacles on plain floats: nearest point, distance, inside, rays.

`lrp.sim.obstacles` builds the obstacles' union with shapely once per world; this module
turns its boundary into segments and a uniform grid, so that what the physics and the
sensors ask every step costs a few float operations instead of a trip into GEOS (about
10-15 µs per call for one point, mostly making the point and crossing into C). Distances
and nearest points use GEOS's own formulas in GEOS's order (`DistanceOp`: rings in order,
the first strictly smaller distance wins, a point inside or on an obstacle is at distance
0), so they are the same floats shapely gives; ``tests/sim/test_segments.py`` compares both
on random points. Two differences, both at the level of rounding: a point closer than about
1e-12 mm to a boundary may be called inside here (exact arithmetic) and outside by GEOS
(double-double), or the reverse, with a distance below 1e-12 mm either way; and a ray's hit
point is computed here in one way, which may differ from GEOS's overlay in the last bits
(about 1e-13 mm on a range reading).
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction
from typing import Any

import numpy as np
import shapely

Segment = tuple[float, float, float, float]  # ax, ay, bx, by

#: Grid spacing for nearest-point queries (mm): each cell lists only the segments that can
#: be nearest to some point in it; coarser in big arenas, to keep at most `MAX_CELLS` cells.
CELL_MM = 25.0
#: Coarser grid spacing for ray casts (mm): each cell lists the segments crossing it.
RAY_CELL_MM = 100.0
MAX_CELLS = 1 << 15
#: Slack on the candidate test (mm): the grid is built with numpy, queries run in Python.
_SLACK = 1e-6

_OUTSIDE, _INSIDE, _MIXED = 0, 1, 2


def boundary_segments(geometry: Any) -> tuple[Segment, ...]:
    """The segments of every ring of `geometry`'s polygons, in GEOS's order (each polygon's
    shell, then its holes)."""
    segments: list[Segment] = []
    for polygon in shapely.get_parts(geometry):
        for ring in (polygon.exterior, *polygon.interiors):
            coords = [(float(x), float(y)) for x, y in ring.coords]
            segments.extend((ax, ay, bx, by) for (ax, ay), (bx, by) in itertools.pairwise(coords))
    return tuple(segments)


def _grid_distances(segments: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Distance from every point to every segment (rows: points), vectorised."""
    ax, ay, bx, by = (segments[:, k][None, :] for k in range(4))
    px, py = xs[:, None], ys[:, None]
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(length2 > 0, ((px - ax) * dx + (py - ay) * dy) / length2, 0.0)
    r = np.clip(r, 0.0, 1.0)
    distances: np.ndarray = np.hypot(px - (ax + r * dx), py - (ay + r * dy))
    return distances


class SegmentIndex:
    """Queries against the boundary of `geometry` (polygons; not empty), with grids covering
    `bounds` (``(xmin, ymin, xmax, ymax)``, which must contain the geometry). Points outside
    the grid are answered by looking at every segment."""

    def __init__(self, geometry: Any, bounds: tuple[float, float, float, float],
                 cell: float = CELL_MM, ray_cell: float = RAY_CELL_MM) -> None:
        self.segments = boundary_segments(geometry)
        x0, y0, x1, y1 = bounds
        area = max(x1 - x0, 1.0) * max(y1 - y0, 1.0)
        cell = max(cell, math.sqrt(area / MAX_CELLS))
        ray_cell = max(ray_cell, math.sqrt(area / MAX_CELLS))
        self._x0, self._y0 = x0, y0
        self._cell = cell
        self._columns = max(1, math.ceil((x1 - x0) / cell))
        self._rows = max(1, math.ceil((y1 - y0) / cell))
        self._cells = self._nearest_cells(geometry)
        self._row_segments = self._crossing_rows()
        self._ray_cell = ray_cell
        self._ray_columns = max(1, math.ceil((x1 - x0) / ray_cell))
        self._ray_rows = max(1, math.ceil((y1 - y0) / ray_cell))
        self._ray_cells = self._crossed_cells()

    # -- building ---------------------------------------------------------------------------

    def _nearest_cells(self, geometry: Any) -> list[tuple[int, tuple[Segment, ...]]]:
        """Per cell: whether it is all outside, all inside or mixed, and the segments that
        can be nearest to one of its points (within the nearest one to its centre plus the
        cell's diagonal), in ring order. Vectorised over a band of rows at a time."""
        cell, columns, rows = self._cell, self._columns, self._rows
        half_diagonal = cell * math.sqrt(0.5)
        array = np.array(self.segments, dtype=float)
        shared: dict[bytes, tuple[int, tuple[Segment, ...]]] = {}
        cells: list[tuple[int, tuple[Segment, ...]]] = []
        band = max(1, 1_000_000 // max(1, columns * len(self.segments)))
        for first in range(0, rows, band):
            count = min(band, rows - first)
            ys = np.repeat(self._y0 + (np.arange(first, first + count) + 0.5) * cell, columns)
            xs = np.tile(self._x0 + (np.arange(columns) + 0.5) * cell, count)
            distances = _grid_distances(array, xs, ys)
            nearest = distances.min(axis=1)
            near = distances <= (nearest + 2 * half_diagonal + _SLACK)[:, None]
            inside = shapely.intersects_xy(geometry, xs, ys)
            states = np.where(nearest > half_diagonal + _SLACK,
                              np.where(inside, _INSIDE, _OUTSIDE), _MIXED).astype(np.uint8)
            keys = np.packbits(near, axis=1)
            for index in range(len(xs)):
                key = bytes([states[index]]) + keys[index].tobytes()
                found = shared.get(key)
                if found is None:
                    segments = tuple(self.segments[k] for k in np.flatnonzero(near[index]))
                    found = shared[key] = (int(states[index]), segments)
                cells.append(found)
        return cells

    def _crossing_rows(self) -> list[tuple[Segment, ...]]:
        """Per grid row, the segments whose y-range meets the row (for the crossing test)."""
        rows = []
        for row in range(self._rows):
            low = self._y0 + row * self._cell - _SLACK
            high = low + self._cell + 2 * _SLACK
            rows.append(tuple(s for s in self.segments
                              if min(s[1], s[3]) <= high and max(s[1], s[3]) >= low))
        return rows

    def _crossed_cells(self) -> list[tuple[Segment, ...]]:
        """Per ray cell, the segments whose bounding box meets it (a superset of those
        crossing it: a ray tests a few more than it needs to, never fewer)."""
        columns = self._ray_columns
        found: list[list[Segment]] = [[] for _ in range(columns * self._ray_rows)]
        for segment in self.segments:
            ax, ay, bx, by = segment
            low_column, high_column = self._ray_span(min(ax, bx), max(ax, bx), self._x0, columns)
            low_row, high_row = self._ray_span(min(ay, by), max(ay, by), self._y0,
                                               self._ray_rows)
            for row in range(low_row, high_row + 1):
                for column in range(low_column, high_column + 1):
                    found[row * columns + column].append(segment)
        return [tuple(segments) for segments in found]

    def _ray_span(self, low: float, high: float, origin: float, count: int) -> tuple[int, int]:
        first = int(math.floor((low - _SLACK - origin) / self._ray_cell))
        last = int(math.floor((high + _SLACK - origin) / self._ray_cell))
        return max(first, 0), min(last, count - 1)

    # -- queries ----------------------------------------------------------------------------

    def _look_up(self, x: float, y: float) -> tuple[int, tuple[Segment, ...], tuple[Segment, ...]]:
        """The cell state, nearest-point candidates and crossing-test segments at (x, y)."""
        u = (x - self._x0) / self._cell
        v = (y - self._y0) / self._cell
        if 0.0 <= u < self._columns and 0.0 <= v < self._rows:
            row = int(v)
            state, candidates = self._cells[row * self._columns + int(u)]
            return state, candidates, self._row_segments[row]
        return _MIXED, self.segments, self.segments

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        """The boundary point nearest to (`x`, `y`) and its distance, ``(px, py, distance)``;
        ``(x, y, 0.0)`` inside an obstacle or on its boundary (as GEOS's nearest points)."""
        state, candidates, crossing = self._look_up(x, y)
        if state == _INSIDE or (state == _MIXED and _inside(x, y, crossing)):
            return (x, y, 0.0)
        best = math.inf
        chosen = candidates[0]
        for segment in candidates:
            distance = _point_to_segment(x, y, segment)
            if distance < best:
                best, chosen = distance, segment
        if best == 0.0:
            return (x, y, 0.0)
        px, py = _closest_point(x, y, chosen)
        return (px, py, math.hypot(x - px, y - py))

    def distance(self, x: float, y: float) -> float:
        """Distance from (`x`, `y`) to the obstacles: 0 inside one (as GEOS's distance)."""
        state, candidates, crossing = self._look_up(x, y)
        if state == _INSIDE or (state == _MIXED and _inside(x, y, crossing)):
            return 0.0
        best = math.inf
        for segment in candidates:
            distance = _point_to_segment(x, y, segment)
            if distance < best:
                best = distance
        return best

    def inside(self, x: float, y: float) -> bool:
        """Whether (`x`, `y`) is inside an obstacle (a point on a boundary may go either way)."""
        state, _, crossing = self._look_up(x, y)
        return state == _INSIDE or (state == _MIXED and _inside(x, y, crossing))

    def ray(self, x: float, y: float, end_x: float, end_y: float) -> float | None:
        """How far from (`x`, `y`) the segment to (`end_x`, `end_y`) first meets an obstacle
        (0 if it starts inside one); None if it meets none."""
        if self.inside(x, y):
            return 0.0
        dx, dy = end_x - x, end_y - y
        cell = self._ray_cell
        u = (x - self._x0) / cell
        v = (y - self._y0) / cell
        if not (0.0 <= u < self._ray_columns and 0.0 <= v < self._ray_rows):
            hit = _first_hit(x, y, dx, dy, self.segments)
            return None if hit is None else math.hypot(hit * dx, hit * dy)
        column, row = int(u), int(v)
        # Walk the cells the segment crosses, in order (Amanatides & Woo): a hit found in
        # the cells so far that comes before the current cell's exit is the first one.
        step_column = 1 if dx > 0 else -1
        step_row = 1 if dy > 0 else -1
        next_u = (column + (dx > 0)) if dx else math.inf
        next_v = (row + (dy > 0)) if dy else math.inf
        exit_u = (next_u - u) * cell / dx if dx else math.inf
        exit_v = (next_v - v) * cell / dy if dy else math.inf
        delta_u = abs(cell / dx) if dx else math.inf
        delta_v = abs(cell / dy) if dy else math.inf
        best = math.inf
        while True:
            hit = _first_hit(x, y, dx, dy, self._ray_cells[row * self._ray_columns + column])
            if hit is not None and hit < best:
                best = hit
            leave = exit_u if exit_u < exit_v else exit_v
            if best <= leave or leave >= 1.0:
                break
            if exit_u < exit_v:
                column += step_column
                exit_u += delta_u
                if not 0 <= column < self._ray_columns:
                    break
            else:
                row += step_row
                exit_v += delta_v
                if not 0 <= row < self._ray_rows:
                    break
        return None if best > 1.0 else math.hypot(best * dx, best * dy)


def _point_to_segment(x: float, y: float, segment: Segment) -> float:
    """GEOS's `Distance::pointToSegment`, operation for operation."""
    ax, ay, bx, by = segment
    if ax == bx and ay == by:
        return math.sqrt((x - ax) * (x - ax) + (y - ay) * (y - ay))
    length2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay)
    r = ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / length2
    if r <= 0.0:
        return math.sqrt((x - ax) * (x - ax) + (y - ay) * (y - ay))
    if r >= 1.0:
        return math.sqrt((x - bx) * (x - bx) + (y - by) * (y - by))
    s = ((ay - y) * (bx - ax) - (ax - x) * (by - ay)) / length2
    return abs(s) * math.sqrt(length2)


def _closest_point(x: float, y: float, segment: Segment) -> tuple[float, float]:
    """GEOS's `LineSegment::closestPoint`: the projection if it falls inside the segment,
    else the nearer end."""
    ax, ay, bx, by = segment
    if (x == ax and y == ay) or (x == bx and y == by):
        return (x, y)
    dx, dy = bx - ax, by - ay
    r = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
    if 0.0 < r < 1.0:
        return (ax + r * dx, ay + r * dy)
    to_a = math.sqrt((ax - x) * (ax - x) + (ay - y) * (ay - y))
    to_b = math.sqrt((bx - x) * (bx - x) + (by - y) * (by - y))
    return (ax, ay) if to_a < to_b else (bx, by)


def _inside(x: float, y: float, segments: tuple[Segment, ...]) -> bool:
    """Whether (x, y) is inside or on the boundary of the rings `segments` belong to (all
    those meeting its row): GEOS's ray-crossing rules (`RayCrossingCounter`), with its
    exact orientation test, so points a rounding error away from a boundary go the same way."""
    crossings = 0
    for ax, ay, bx, by in segments:
        if ax < x and bx < x:
            continue  # wholly to the left of the point
        if x == bx and y == by:
            return True  # on a vertex
        if ay == y and by == y:  # horizontal, on the point's line
            if min(ax, bx) <= x <= max(ax, bx):
                return True
            continue
        if (ay > y and by <= y) or (by > y and ay <= y):  # crosses the point's line
            orientation = _orientation(ax, ay, bx, by, x, y)
            if orientation == 0:
                return True  # on the segment
            if by < ay:
                orientation = -orientation
            if orientation > 0:
                crossings += 1
    return crossings % 2 == 1


#: Shewchuk's error bound for the float determinant of `_orientation`.
_ORIENTATION_BOUND = (3.0 + 16.0 * 2.0 ** -53) * 2.0 ** -53


def _orientation(ax: float, ay: float, bx: float, by: float, x: float, y: float) -> int:
    """1 if (x, y) is left of a->b, -1 if right, 0 if on the line: exact (the float
    determinant when its error bound allows, else rational arithmetic)."""
    left = (ax - x) * (by - y)
    right = (ay - y) * (bx - x)
    determinant = left - right
    if abs(determinant) > _ORIENTATION_BOUND * (abs(left) + abs(right)):
        return 1 if determinant > 0 else -1
    exact = ((Fraction(ax) - Fraction(x)) * (Fraction(by) - Fraction(y))
             - (Fraction(ay) - Fraction(y)) * (Fraction(bx) - Fraction(x)))
    return (exact > 0) - (exact < 0)


def _first_hit(x: float, y: float, dx: float, dy: float,
               segments: tuple[Segment, ...]) -> float | None:
    """The smallest t in [0, 1] where (x, y) + t (dx, dy) meets one of `segments`."""
    best: float | None = None
    for ax, ay, bx, by in segments:
        ex, ey = bx - ax, by - ay
        denominator = dx * ey - dy * ex
        if denominator == 0.0:
            continue  # parallel: its ends are shared with the segments either side
        ox, oy = ax - x, ay - y
        t = (ox * ey - oy * ex) / denominator
        s = (ox * dy - oy * dx) / denominator
        if 0.0 <= t <= 1.0 and 0.0 <= s <= 1.0 and (best is None or t < best):
            best = t
    return best
