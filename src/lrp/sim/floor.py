"""The floor's light field: what the ground-pointing light sensor sees at each point.

Built once per world and spot size, on a regular grid, so that a sensor reading during a run
is a bilinear lookup instead of geometry.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import shapely

from .world import World

#: Grid spacing of the precomputed light field, mm. The field is smooth (the spot blurs
#: the line's edges), so bilinear interpolation on this grid is within a count or two.
RESOLUTION_MM = 2.0


def spot_coverage(distance: np.ndarray, line_width: float, spot_radius: float) -> np.ndarray:
    """Fraction of a circular spot covered by a straight stroke, given spot-to-centreline distance.

    Exact for a straight stroke of `line_width`; for curves whose radius is large compared
    with the spot, it is a close approximation.
    """
    half = line_width / 2
    return _disc_below(half - distance, spot_radius) - _disc_below(-half - distance, spot_radius)


def _disc_below(offset: np.ndarray, radius: float) -> np.ndarray:
    """Fraction of a disc of `radius` lying on one side of a chord at signed `offset` from its centre."""
    s = np.clip(offset / radius, -1.0, 1.0)
    return (np.arccos(-s) + s * np.sqrt(1.0 - s * s)) / math.pi


class FloorMap:
    """Brightness (0..255, before rounding) of the floor as seen through the light sensor's spot.

    Outside the arena the floor is white. Where lines cross, the darker reading wins.
    """

    def __init__(self, world: World, spot_radius: float, resolution: float = RESOLUTION_MM):
        self.resolution = resolution
        self.white = float(world.white)
        width, height = world.size
        self._columns = int(math.ceil(width / resolution)) + 1
        self._rows = int(math.ceil(height / resolution)) + 1
        self._field = self._compute(world, spot_radius)
        self._item = self._field.item

    def _compute(self, world: World, spot_radius: float) -> np.ndarray:
        xs = np.arange(self._columns) * self.resolution
        ys = np.arange(self._rows) * self.resolution
        grid_x, grid_y = np.meshgrid(xs, ys)
        flat_x, flat_y = grid_x.ravel(), grid_y.ravel()
        coverage = np.zeros(flat_x.shape)
        for line in world.lines:
            centreline = shapely.LineString(line.path())
            band = centreline.buffer(line.width / 2 + spot_radius + 2 * self.resolution)
            shapely.prepare(band)
            near = np.flatnonzero(shapely.contains_xy(band, flat_x, flat_y))
            points = shapely.points(flat_x[near], flat_y[near])
            distance = shapely.distance(centreline, points)
            covered = spot_coverage(distance, line.width, spot_radius)
            coverage[near] = np.maximum(coverage[near], covered)
        brightness = world.white + (world.dark - world.white) * coverage
        return brightness.reshape(self._rows, self._columns)

    @property
    def field(self) -> np.ndarray:
        """The brightness grid (read-only view), rows along y, columns along x."""
        view = self._field.view()
        view.flags.writeable = False
        return view

    def brightness(self, x: float, y: float) -> float:
        """Bilinearly interpolated brightness at floor point (`x`, `y`) mm."""
        u = x / self.resolution
        v = y / self.resolution
        column = math.floor(u)
        row = math.floor(v)
        if not (0 <= column < self._columns - 1 and 0 <= row < self._rows - 1):
            return self.white
        fu = u - column
        fv = v - row
        item = self._item
        bottom = item(row, column) * (1 - fu) + item(row, column + 1) * fu
        top = item(row + 1, column) * (1 - fu) + item(row + 1, column + 1) * fu
        return bottom * (1 - fv) + top * fv


@functools.lru_cache(maxsize=8)
def floor_map(world: World, spot_radius: float) -> FloorMap:
    """The (shared, read-only) floor map of `world` for a spot of `spot_radius`.

    Memoised because building one takes a noticeable fraction of a second and worlds are
    immutable values; runs never write to it, so sharing cannot couple two simulations.
    """
    return FloorMap(world, spot_radius)
