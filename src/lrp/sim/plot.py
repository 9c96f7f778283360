"""Trajectory plots: a world (floor lines, obstacles) with the robot's path drawn over it.

A pure function of a world and a list of samples, rendered to a PNG on matplotlib's Agg
canvas. This is the only module of `lrp.sim` that imports matplotlib; it uses no pyplot, so
it changes no global backend or figure state and may run on any thread.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, PathPatch, Rectangle
from matplotlib.path import Path as MplPath

from .obstacles import obstacle_shapes
from .trajectory import Sample
from .world import World

_PALETTE = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
            "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
_UNLABELLED = "(unlabelled)"


def plot_trajectory(
    world: World,
    samples: Sequence[Sample],
    out_png: str | Path,
    labels: Sequence[str | None] | None = None,
    title: str | None = None,
    marks: Sequence[tuple[float, float, str]] = (),
) -> Path:
    """Draw `world` and the path through `samples` to `out_png`; returns the path written.

    Path segments are coloured by label: `labels` (one per sample) if given, else each
    sample's own `label`. The legend lists the labels in order of first appearance. `marks`
    are ``(x, y, text)`` points to annotate, such as where transitions fired. The axes are
    in mm with equal aspect.
    """
    if labels is not None and len(labels) != len(samples):
        raise ValueError(f"expected {len(samples)} labels (one per sample), got {len(labels)}")
    names = [sample.label for sample in samples] if labels is None else list(labels)
    figure = Figure(figsize=(10, 10 * world.size[1] / world.size[0] + 0.8))
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    _draw_world(axes, world)
    _draw_path(axes, samples, [_UNLABELLED if n is None else n for n in names], world)
    for x, y, text in marks:
        axes.plot([x], [y], marker="o", color="black", markersize=4, zorder=5)
        axes.annotate(text, (x, y), xytext=(8, 8), textcoords="offset points", fontsize=9,
                      zorder=5, bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85})
    axes.set_xlim(-30, world.size[0] + 30)
    axes.set_ylim(-30, world.size[1] + 30)
    axes.set_aspect("equal")
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    axes.set_title(title if title is not None else f"world '{world.name}'")
    out = Path(out_png)
    figure.savefig(out, dpi=110, bbox_inches="tight")
    return out


def _draw_world(axes: Axes, world: World) -> None:
    width, height = world.size
    floor_grey = str(world.white / 255)
    axes.add_patch(Rectangle((0, 0), width, height, facecolor=floor_grey, edgecolor="none"))
    line_grey = str(world.dark / 255)
    for line in world.lines:
        stroke = shapely.LineString(line.path()).buffer(line.width / 2)
        # Half-transparent, so the path drawn on top of the line stays readable.
        _fill(axes, stroke, facecolor=line_grey, edgecolor="none", alpha=0.45, zorder=1)
    for shape in obstacle_shapes(world):
        _fill(axes, shape, facecolor="#8b5a2b", edgecolor="#4a2f14", zorder=2)


def _fill(axes: Axes, shape: shapely.geometry.base.BaseGeometry, **style: object) -> None:
    """Fill a (multi)polygon, leaving its holes see-through (the inside of a closed track)."""
    for part in getattr(shape, "geoms", [shape]):
        if part.is_empty:
            continue
        rings = [part.exterior, *part.interiors]
        outline = MplPath.make_compound_path(
            *(MplPath(np.asarray(ring.coords), closed=True) for ring in rings)
        )
        axes.add_patch(PathPatch(outline, **style))


def _draw_path(axes: Axes, samples: Sequence[Sample], names: list[str], world: World) -> None:
    if not samples:
        return
    order = list(dict.fromkeys(names[1:]))
    colours = {name: _PALETTE[i % len(_PALETTE)] for i, name in enumerate(order)}
    points = np.array([(s.x, s.y) for s in samples])
    if len(points) > 1:
        segments = np.stack([points[:-1], points[1:]], axis=1)
        # A segment takes the label of the sample it ends in: the state that moved the robot.
        segment_colours = [colours[name] for name in names[1:]]
        axes.add_collection(LineCollection(list(segments), colors=segment_colours, linewidths=2.0,
                                           zorder=3))
    first, last = samples[0], samples[-1]
    radius = world.robot.body_radius
    axes.add_patch(Circle((first.x, first.y), radius, fill=False, linestyle="--",
                          edgecolor="black", zorder=4))
    axes.add_patch(Circle((last.x, last.y), radius, fill=False, edgecolor="black", zorder=4))
    axes.plot([last.x, last.x + radius * np.cos(last.theta)],
              [last.y, last.y + radius * np.sin(last.theta)], color="black", zorder=4)
    handles = [Line2D([0], [0], color=colours[name], linewidth=3, label=name) for name in order]
    handles.append(Line2D([0], [0], color="black", linestyle="--", label="robot at start"))
    handles.append(Line2D([0], [0], color="black", label="robot at finish"))
    axes.legend(handles=handles, loc="upper right", fontsize=9, framealpha=0.9)
