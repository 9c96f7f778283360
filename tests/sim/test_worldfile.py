"""World files: built-ins load, and every malformed world names its file and the bad field."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lrp.sim import Simulation, World, WorldError, builtin_worlds, load_world, parse_world

MINIMAL = """\
[arena]
size = [1000, 800]

[robot]
start = { x = 500, y = 400, theta = 0 }
"""

ROBOT = "[robot]\nstart = { x = 500, y = 400, theta = 0 }\n"
ARENA = "[arena]\nsize = [1000, 800]\n"

#: (world text, the exact message). Each world has exactly one thing wrong.
MALFORMED = [
    (ARENA + "[robot]\nstart = { x = 500, y = 400, theta = 'abc' }\n",
     "robot.start.theta: expected a number, got 'abc'"),
    (MINIMAL + "[[lines]]\npoints = [[0, 0]]\n",
     "lines[0].points: needs at least 2 points, got 1"),
    (MINIMAL + "[[lines]]\nclosed = true\npoints = [[0, 0], [10, 0]]\n",
     "lines[0].points: needs at least 3 points, got 2"),
    (MINIMAL + "[[lines]]\npoints = [[0, 0], [10, 'a']]\n",
     "lines[0].points[1][1]: expected a number, got 'a'"),
    (MINIMAL + "[[lines]]\npoints = [[0, 0], [10, 0]]\nwidth = true\n",
     "lines[0].width: expected a number, got True"),
    (MINIMAL + "[[lines]]\npoints = [[0, 0], [10, 0]]\nsmooth = 1\n",
     "lines[0].smooth: expected true or false, got 1"),
    (MINIMAL + "[[lines]]\npoints = 'none'\n",
     "lines[0].points: expected a list of points [[x, y], ...], got 'none'"),
    ("colour = 'red'\n" + MINIMAL,
     "colour: unknown key; expected one of: name, description, arena, floor, lines, boxes, "
     "walls, robot"),
    (MINIMAL + "[[boxes]]\ncentre = [100, 100]\nsize = [10, 10]\n",
     "boxes[0].centre: unknown key (did you mean 'center'?); expected one of: center, size, "
     "angle"),
    (MINIMAL + "[[boxes]]\nsize = [10, 10]\n", "boxes[0].center: missing required field"),
    (MINIMAL + "[[boxes]]\ncenter = [100, 100]\nsize = [10, 0]\n",
     "boxes[0].size[1]: must be positive, got 0"),
    (MINIMAL + "[[walls]]\npoints = [[0, 0], [10, 0]]\nthickness = -2\n",
     "walls[0].thickness: must be positive, got -2"),
    ("[floor]\nwhite = '255'\n" + MINIMAL, "floor.white: expected a number, got '255'"),
    (ROBOT, "arena: missing required table"),
    (ARENA, "robot: missing required table"),
    (ARENA + "[robot]\n", "robot.start: missing required field"),
    (ARENA + "[robot]\nstart = [1, 2]\n",
     "robot.start: expected a table {x, y, theta}, got a list"),
    (ARENA + "[robot]\nstart = { y = 400 }\n", "robot.start.x: missing required field"),
    (ARENA + "[robot]\nstart = { x = nan, y = 400 }\n",
     "robot.start.x: expected a finite number, got nan"),
    (ARENA + "[robot]\nstart = { x = 500, y = 400, heading = 0 }\n",
     "robot.start.heading: unknown key; expected one of: x, y, theta"),
    ("arena = 3\n" + ROBOT, "arena: expected a table, got 3"),
    ("[arena]\nsize = 5\n" + ROBOT, "arena.size: expected a point [x, y], got 5"),
    ("[arena]\nsize = [1000, -5]\n" + ROBOT, "arena.size[1]: must be positive, got -5"),
    ("[arena]\nsize = [1000, 800]\nborder = 'yes'\n" + ROBOT,
     "arena.border: expected true or false, got 'yes'"),
    ("lines = 5\n" + MINIMAL, "lines: expected an array of tables ([[lines]]), got 5"),
    ("name = 3\n" + MINIMAL, "name: expected a string, got 3"),
    ("[floor]\ndark = 300\n" + MINIMAL, "floor.dark: must be between 0 and 255, got 300"),
    (MINIMAL + "wheel_base = 'wide'\n", "robot.wheel_base: expected a number, got 'wide'"),
    (MINIMAL + "light_offset = 48\n", "robot.light_offset: the light spot must lie under the body"),
    (ARENA + "[robot]\nstart = { x = 20, y = 400 }\n",
     "robot.start: the robot (50 mm radius) must fit in the arena"),
    (MINIMAL + "[[boxes]]\ncenter = [560, 400]\nsize = [40, 40]\n",
     "robot.start: the robot overlaps boxes[0]"),
]


@pytest.mark.parametrize(("text", "message"), MALFORMED)
def test_malformed_world_names_the_file_and_the_bad_field(text: str, message: str) -> None:
    with pytest.raises(WorldError) as caught:
        parse_world(text, "bad.toml")
    assert str(caught.value) == f"bad.toml: {message}"
    assert caught.value.file == "bad.toml"
    assert caught.value.field == message.split(": ", 1)[0]


def test_toml_syntax_error_is_a_world_error_with_line_and_column() -> None:
    with pytest.raises(WorldError) as caught:
        parse_world(ARENA + "[robot\nstart = 1\n", "bad.toml")
    error = caught.value
    assert (error.file, error.line, error.field) == ("bad.toml", 3, None)
    assert re.fullmatch(r"bad\.toml:3:\d+: TOML syntax error: .+", str(error))


def test_load_world_reads_a_file_and_remembers_where_from(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(MINIMAL + "[[lines]]\npoints = [[100, 400], [900, 400]]\n", "utf-8")
    world = load_world(path)
    assert (world.name, world.source, world.size) == ("mine", str(path), (1000.0, 800.0))
    assert world.lines[0].points == ((100.0, 400.0), (900.0, 400.0))


def test_a_missing_file_is_a_world_error(tmp_path: Path) -> None:
    with pytest.raises(WorldError, match=r"missing\.toml: cannot read world file"):
        load_world(tmp_path / "missing.toml")


def test_a_file_that_is_not_utf8_is_a_world_error(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"# ok\nname = 'caf\xe9'\n")
    with pytest.raises(WorldError) as caught:
        load_world(path)
    assert str(caught.value) == f"{path}:2:12: not UTF-8 text (byte 0xe9)"


def test_an_unknown_built_in_name_lists_the_built_ins() -> None:
    with pytest.raises(WorldError, match=r"no built-in world named 'lin' \(built-in: line, "):
        load_world("lin")


def test_angles_in_files_are_degrees() -> None:
    world = parse_world(ARENA + "[robot]\nstart = { x = 500, y = 400, theta = 90 }\n"
                        "[[boxes]]\ncenter = [100, 100]\nsize = [20, 40]\nangle = 90\n")
    assert world.start.theta == pytest.approx(math.pi / 2)
    assert world.boxes[0].angle == pytest.approx(math.pi / 2)


def test_smooth_rounds_corners_but_keeps_the_ends() -> None:
    world = parse_world(MINIMAL + "[[lines]]\nsmooth = true\npoints = [[100, 100], [500, 100], "
                        "[500, 500]]\n")
    points = world.lines[0].points
    assert points[0] == (100.0, 100.0) and points[-1] == (500.0, 500.0)
    assert len(points) > 10 and (500.0, 100.0) not in points


def test_built_in_worlds_are_shipped() -> None:
    assert {"line", "oval", "maze"} <= set(builtin_worlds())


@pytest.mark.parametrize("name", ["line", "oval", "maze"])
def test_every_built_in_world_loads(name: str) -> None:
    world = load_world(name)
    assert isinstance(world, World) and world.name == name and world.description


@pytest.mark.parametrize("name", ["line", "oval"])
def test_line_worlds_start_the_robot_on_the_line(name: str) -> None:
    assert Simulation(name).bindings()["light"].read() < 118


def test_the_line_world_has_a_box_at_each_end_of_an_open_line() -> None:
    world = load_world("line")
    assert len(world.lines) == 1 and not world.lines[0].closed and len(world.boxes) == 2
    assert not load_world("maze").lines and load_world("maze").walls


_TOML_VALUES = st.one_of(
    st.integers(-10**6, 10**6).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "true", "false", "'abc'", "[]", "[1]", "[1, 2]",
                     "[[1, 2], [3, 4]]", "{}", "{ x = 1 }", "[1, 'a']", "1979-05-27"]),
)


@settings(max_examples=150, deadline=None)
@given(slot=st.integers(0, 5), value=_TOML_VALUES)
def test_any_value_anywhere_gives_a_world_or_a_world_error(slot: int, value: str) -> None:
    fields = ["1000", "400", "0", "[[0, 0], [10, 10]]", "20", "[100, 100]"]
    fields[slot] = value
    text = (f"[arena]\nsize = [{fields[0]}, 800]\n[robot]\nstart = {{ x = 500, y = {fields[1]}, "
            f"theta = {fields[2]} }}\n[[lines]]\npoints = {fields[3]}\nwidth = {fields[4]}\n"
            f"[[boxes]]\ncenter = {fields[5]}\nsize = [10, 10]\n")
    try:
        parse_world(text, "fuzz.toml")
    except WorldError as error:
        assert str(error).startswith("fuzz.toml")


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=80))
def test_arbitrary_text_gives_a_world_or_a_world_error(text: str) -> None:
    try:
        parse_world(text, "fuzz.toml")
    except WorldError as error:
        assert str(error).startswith("fuzz.toml")
