"""World files: TOML text to a `World` value, with every field checked on load.

Problems are reported as one `WorldError` naming the file and the dotted path of the bad
field (``robot.start.theta: expected a number, got 'abc'``), never as a raw traceback.
The format is documented in docs/simulator.md; built-in worlds live in ``lrp/sim/worlds``.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import tomllib
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import shapely

from .obstacles import obstacle_shapes
from .world import Box, FloorLine, Point, Pose, RobotSpec, Wall, World, rounded

T = TypeVar("T")

# Limits on what a world may hold, so that an absurd file is refused with a message instead
# of exhausting memory: the floor map grows with the lines' length and width (about 0.6 MB per
# metre of a 20 mm line, 1.5 MB per metre of a 200 mm one) and the arena is bounded for the
# sake of every map built over it.
MAX_ARENA_MM = 1_000_000.0  # 1 km a side
MAX_LINE_WIDTH_MM = 200.0
MAX_LINES_LENGTH_MM = 100_000.0  # 100 m of line in all
MAX_LIGHT_RADIUS_MM = 100.0


class WorldError(Exception):
    """A world file could not be loaded; `file`, `field` (dotted path) and `line`/`column`
    (for TOML syntax errors) say where, `problem` says what."""

    def __init__(
        self,
        problem: str,
        *,
        file: str | None = None,
        field: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ):
        self.problem = problem
        self.file = file
        self.field = field
        self.line = line
        self.column = column
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file or "<world>"
        if self.line is not None:
            where += f":{self.line}:{self.column or 1}"
        if self.field:
            return f"{where}: {self.field}: {self.problem}"
        return f"{where}: {self.problem}"


class _Invalid(Exception):
    """Internal: a field failed validation (converted to `WorldError` at the top)."""

    def __init__(self, field: str, problem: str):
        super().__init__(field, problem)
        self.field = field
        self.problem = problem


def builtin_worlds() -> tuple[str, ...]:
    """The names of the worlds shipped with lrp, for ``load_world(name)``."""
    folder = resources.files("lrp.sim") / "worlds"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


def load_world(world: str | Path) -> World:
    """Load a world: a built-in by name (``"line"``), or a TOML file by `Path`.

    A string that ends in ``.toml`` or contains a path separator is treated as a path.
    Raises `WorldError` for a missing file, a TOML syntax error or a schema violation.
    """
    if isinstance(world, str) and not world.endswith(".toml") and "/" not in world:
        if world not in builtin_worlds():
            known = ", ".join(builtin_worlds())
            raise WorldError(f"no built-in world named {world!r} (built-in: {known})")
        text = (resources.files("lrp.sim") / "worlds" / f"{world}.toml").read_text("utf-8")
        return parse_world(text, f"{world}.toml", default_name=world)
    path = Path(world)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise WorldError(f"cannot read world file: {error.strerror}", file=str(path)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        raise WorldError(f"not UTF-8 text (byte 0x{data[error.start]:02x})", file=str(path),
                         line=line, column=column) from None
    return parse_world(text, str(path), default_name=path.stem)


def parse_world(text: str, file: str = "<world>", *, default_name: str = "world") -> World:
    """Parse and check world TOML `text`; `file` is only used in error messages."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\s*\(at line (\d+), column (\d+)\)$", message)
        if found is None:
            raise WorldError(f"TOML syntax error: {message}", file=file) from None
        raise WorldError(
            f"TOML syntax error: {message[: found.start()]}",
            file=file,
            line=int(found.group(1)),
            column=int(found.group(2)),
        ) from None
    try:
        world = _world(data, default_name)
        _check_start(world)
    except _Invalid as invalid:
        raise WorldError(invalid.problem, file=file, field=invalid.field) from None
    return dataclasses.replace(world, source=file)


# -- the schema -------------------------------------------------------------------------

_TOP = ("name", "description", "arena", "floor", "lines", "boxes", "walls", "robot")
_ROBOT = (
    "start", "wheel_base", "max_wheel_speed", "body_radius", "light_offset", "light_radius",
    "range_max",
)


def _world(data: dict[str, Any], default_name: str) -> World:
    _keys(data, "", _TOP)
    arena = _table(data, "arena", required=True)
    _keys(arena, "arena", ("size", "border"))
    size = _point(_get(arena, "arena", "size"), "arena.size")
    for index, extent in enumerate(size):
        _positive(extent, f"arena.size[{index}]")
        _at_most(extent, f"arena.size[{index}]", MAX_ARENA_MM, " (1 km)")
    floor = _table(data, "floor")
    _keys(floor, "floor", ("white", "dark"))
    robot = _table(data, "robot", required=True)
    _keys(robot, "robot", _ROBOT)
    lines = tuple(_items(data, "lines", _line))
    length = sum(shapely.LineString(line.path()).length for line in lines)
    if length > MAX_LINES_LENGTH_MM:
        raise _Invalid("lines", f"{length / 1000:g} m of line in all is more than the limit "
                                f"of {MAX_LINES_LENGTH_MM / 1000:g} m")
    return World(
        name=_opt(data, "", "name", _string, default_name),
        description=_opt(data, "", "description", _string, ""),
        size=size,
        border=_opt(arena, "arena", "border", _boolean, True),
        white=_opt(floor, "floor", "white", _brightness, 230.0),
        dark=_opt(floor, "floor", "dark", _brightness, 20.0),
        lines=lines,
        boxes=tuple(_items(data, "boxes", _box)),
        walls=tuple(_items(data, "walls", _wall)),
        start=_start(_get(robot, "robot", "start"), "robot.start"),
        robot=_robot_spec(robot),
    )


def _line(table: dict[str, Any], path: str) -> FloorLine:
    _keys(table, path, ("points", "width", "closed", "smooth"))
    closed = _opt(table, path, "closed", _boolean, False)
    points = _points(_get(table, path, "points"), f"{path}.points", 3 if closed else 2)
    width = _opt(table, path, "width", _number, 20.0)
    if _opt(table, path, "smooth", _boolean, False):
        points = rounded(points, closed)
    _at_most(_positive(width, f"{path}.width"), f"{path}.width", MAX_LINE_WIDTH_MM)
    return FloorLine(points, width, closed)


def _box(table: dict[str, Any], path: str) -> Box:
    _keys(table, path, ("center", "size", "angle"))
    center = _point(_get(table, path, "center"), f"{path}.center")
    size = _point(_get(table, path, "size"), f"{path}.size")
    for index, extent in enumerate(size):
        _positive(extent, f"{path}.size[{index}]")
    angle = _opt(table, path, "angle", _number, 0.0)
    return Box(center, size, math.radians(angle))


def _wall(table: dict[str, Any], path: str) -> Wall:
    _keys(table, path, ("points", "thickness"))
    points = _points(_get(table, path, "points"), f"{path}.points", 2)
    thickness = _opt(table, path, "thickness", _number, 10.0)
    return Wall(points, _positive(thickness, f"{path}.thickness"))


def _start(value: object, path: str) -> Pose:
    if not isinstance(value, dict):
        raise _Invalid(path, f"expected a table {{x, y, theta}}, got {_show(value)}")
    _keys(value, path, ("x", "y", "theta"))
    x = _number(_get(value, path, "x"), f"{path}.x")
    y = _number(_get(value, path, "y"), f"{path}.y")
    theta = _opt(value, path, "theta", _number, 0.0)
    return Pose(x, y, math.radians(theta))


def _robot_spec(table: dict[str, Any]) -> RobotSpec:
    defaults = RobotSpec()
    values = {}
    for key in _ROBOT[1:]:
        value = _opt(table, "robot", key, _number, getattr(defaults, key))
        values[key] = _positive(value, f"robot.{key}")
    _at_most(values["light_radius"], "robot.light_radius", MAX_LIGHT_RADIUS_MM)
    spec = RobotSpec(**values)
    if spec.light_offset + spec.light_radius > spec.body_radius:
        raise _Invalid("robot.light_offset", "the light spot must lie under the body")
    return spec


def _check_start(world: World) -> None:
    """The robot must start inside the arena and clear of every obstacle."""
    start, radius = world.start, world.robot.body_radius
    width, height = world.size
    if not (radius <= start.x <= width - radius and radius <= start.y <= height - radius):
        raise _Invalid("robot.start", f"the robot ({radius:g} mm radius) must fit in the arena")
    body = shapely.Point(start.x, start.y).buffer(radius)
    names = [f"boxes[{i}]" for i in range(len(world.boxes))]
    names += [f"walls[{i}]" for i in range(len(world.walls))]
    for name, shape in zip(names, obstacle_shapes(world), strict=False):
        if body.intersects(shape):
            raise _Invalid("robot.start", f"the robot overlaps {name}")


# -- field readers ----------------------------------------------------------------------


def _show(value: object) -> str:
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _keys(table: dict[str, Any], path: str, allowed: tuple[str, ...]) -> None:
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            expected = ", ".join(allowed)
            raise _Invalid(_join(path, key), f"unknown key{hint}; expected one of: {expected}")


def _get(table: dict[str, Any], path: str, key: str) -> Any:
    if key not in table:
        raise _Invalid(_join(path, key), "missing required field")
    return table[key]


def _opt(
    table: dict[str, Any], path: str, key: str, read: Callable[[Any, str], T], default: T
) -> T:
    return read(table[key], _join(path, key)) if key in table else default


def _table(data: dict[str, Any], key: str, *, required: bool = False) -> dict[str, Any]:
    if key not in data:
        if required:
            raise _Invalid(key, "missing required table")
        return {}
    value = data[key]
    if not isinstance(value, dict):
        raise _Invalid(key, f"expected a table, got {_show(value)}")
    return value


def _items(
    data: dict[str, Any], key: str, read: Callable[[dict[str, Any], str], T]
) -> list[T]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise _Invalid(key, f"expected an array of tables ([[{key}]]), got {_show(value)}")
    items = []
    for index, item in enumerate(value):
        path = f"{key}[{index}]"
        if not isinstance(item, dict):
            raise _Invalid(path, f"expected a table, got {_show(item)}")
        items.append(read(item, path))
    return items


def _number(value: object, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _Invalid(path, f"expected a number, got {_show(value)}")
    if not math.isfinite(value):
        raise _Invalid(path, f"expected a finite number, got {value!r}")
    return float(value)


def _positive(value: float, path: str) -> float:
    if value <= 0:
        raise _Invalid(path, f"must be positive, got {value:g}")
    return value


def _at_most(value: float, path: str, limit: float, note: str = "") -> float:
    if value > limit:
        raise _Invalid(path, f"{value:g} mm is more than the limit of {limit:.0f} mm{note}")
    return value


def _brightness(value: object, path: str) -> float:
    number = _number(value, path)
    if not 0 <= number <= 255:
        raise _Invalid(path, f"must be between 0 and 255, got {number:g}")
    return number


def _string(value: object, path: str) -> str:
    if not isinstance(value, str):
        raise _Invalid(path, f"expected a string, got {_show(value)}")
    return value


def _boolean(value: object, path: str) -> bool:
    if not isinstance(value, bool):
        raise _Invalid(path, f"expected true or false, got {_show(value)}")
    return value


def _point(value: object, path: str) -> Point:
    if not isinstance(value, list) or len(value) != 2:
        raise _Invalid(path, f"expected a point [x, y], got {_show(value)}")
    return (_number(value[0], f"{path}[0]"), _number(value[1], f"{path}[1]"))


def _points(value: object, path: str, at_least: int) -> tuple[Point, ...]:
    if not isinstance(value, list):
        raise _Invalid(path, f"expected a list of points [[x, y], ...], got {_show(value)}")
    if len(value) < at_least:
        raise _Invalid(path, f"needs at least {at_least} points, got {len(value)}")
    return tuple(_point(item, f"{path}[{index}]") for index, item in enumerate(value))
