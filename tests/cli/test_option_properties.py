"""The acceptance property of issue 6: every option of `lrp run` and `lrp check`, given
random values (nan, inf, huge, negative, empty, paths that are the input, a directory,
/dev/full, an unwritable place), either works or exits with status 2 and one line on
stderr; never a traceback, never a modified input file.

The options are read from the commands themselves, so an option added later is covered
too. Runs are kept short (a tick limit is added when none is given, the manual clock when
no clock is chosen); the examples are derandomised so CI sees the same ones every time.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from pathlib import Path

import click
import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st

from lrp.cli import main

from .helpers import invoke

pytestmark = pytest.mark.skipif(os.name != "posix", reason="/dev/full, /proc and links")

PROGRAM = """\
(var period := [20])
(machine m
  (state a (running [lrp.sleep(0)]))
  (state b)
  (ontime period a -> b t-b)
  (ontime period b -> a t-a))
(spawn m a)
"""
WORLD = "name = 'w'\n[arena]\nsize = [600, 400]\n"

#: Values that usually work, drawn half of the time so that many examples really run.
GOOD_NUMBERS = ["0", "1", "0.5", "2", "max"]
GOOD_WORDS = ["m/a", "m/b", "line", "t-b", "local"]
NUMBERS = ["nan", "inf", "-inf", "1e300", "-1e300", "-1", "0", "1", "0.5", "1e-300",
           "1" + "0" * 40, "", " ", "abc", "max", "0x10", "1_000"]
WORDS = ["m/a", "m/b", "m/zz", "zz/a", "m/a/m/a", "m", "", "line", "maze", "nope", "t-b",
         "a->b", "notification:exception", "notification:zz", "x" * 500, "\u00e9\u00e8"]


class Place:
    """The files one property run works with, made once."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.program = root / "prog.lrp"
        self.program.write_text(PROGRAM, encoding="utf-8")
        self.world = root / "w.toml"
        self.world.write_text(WORLD, encoding="utf-8")
        (root / "folder").mkdir()
        (root / "link.lrp").symlink_to(self.program)
        os.link(self.program, root / "hard.lrp")
        self.digests = {path: self.digest(path) for path in (self.program, self.world)}

    def inputs(self, args: list[str]) -> list[Path]:
        """The files a run with `args` reads: the program, and the world if given."""
        given = [Path(args[i + 1]) for i, word in enumerate(args[:-1]) if word == "--world"]
        return [self.program, *(p for p in given if p == self.world)]

    def reset(self) -> None:
        """Rewrite the world after a run that was free to write over it (it was no input)."""
        if self.digest(self.world) != self.digests[self.world]:
            self.world.write_text(WORLD, encoding="utf-8")

    @staticmethod
    def digest(path: Path) -> str:
        return hashlib.sha256(path.read_bytes()).hexdigest()

    def good_paths(self) -> list[str]:
        return [str(self.root / "out.png"), str(self.root / "out.jsonl"),
                str(self.root / "out.svg"), "-", str(self.world)]

    def paths(self) -> list[str]:
        root = self.root
        return [str(self.program), str(self.world), str(root / "folder"),
                str(root / "folder") + "/", "/dev/full", "/proc/x.png", "/proc/x.jsonl",
                str(root / "missing" / "out.png"), str(root / "out.png"),
                str(root / "out.jsonl"), str(root / "out.txt"), str(root / "out"),
                str(root / "link.lrp"), str(root / "hard.lrp"), "-", "", "/"]


@pytest.fixture(scope="module")
def place():
    with tempfile.TemporaryDirectory(prefix="lrp-options-") as folder:
        yield Place(Path(folder))


def values_for(param: click.Parameter, place: Place) -> st.SearchStrategy[list[str]]:
    """What to give `param` on the command line: its flag, or the flag and a value."""
    flag = max(param.opts, key=len)
    if isinstance(param, click.Option) and param.is_flag:
        return st.just([flag])
    if isinstance(param.type, click.Choice):
        good, bad = list(map(str, param.type.choices)), ["", "nope", "nan"]
    elif isinstance(param.type, (click.types.FloatParamType, click.types.IntParamType)):
        good, bad = GOOD_NUMBERS, NUMBERS
    else:  # a string: a path, a name, a number, anything
        good = [*place.good_paths(), *GOOD_WORDS, *GOOD_NUMBERS]
        bad = [*place.paths(), *WORDS, *NUMBERS]
    values = st.one_of(st.sampled_from(good), st.sampled_from(bad))
    return values.map(lambda value: [flag, value])


def command_options(name: str) -> list[click.Parameter]:
    command = main.commands[name]
    return [p for p in command.params if isinstance(p, click.Option) and p.name != "help"]


def arguments(name: str, place: Place) -> st.SearchStrategy[list[str]]:
    options = command_options(name)
    chosen = st.lists(st.sampled_from(range(len(options))), min_size=1, max_size=4,
                      unique=True)
    return chosen.flatmap(
        lambda picked: st.tuples(*(values_for(options[i], place) for i in picked))
    ).map(lambda parts: [word for part in parts for word in part])


def bounded(args: list[str], simulated: bool) -> list[str]:
    """The same options, made to end soon: a tick limit, and no real waiting; on the
    simulator if `simulated` (and no world was given), so its options apply."""
    extra = []
    headless = {"--clock", "--delay"} & set(args)
    if simulated and not headless and not {"--sim", "--world"} & set(args):
        extra += ["--sim", "line"]
    if "--ticks" not in args and "--duration" not in args:
        extra += ["--ticks", "3"]
    if not {"--clock", "--sim", "--world"} & set(args + extra):
        extra += ["--clock", "manual"]
    return args + extra


def assert_clean(result, place: Place, allowed: tuple[int, ...], inputs: list[Path]) -> None:
    stderr = result.stderr
    event(f"status {result.exit_code}" + (", ran" if "summary: " in stderr else ""))
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    assert result.exit_code in allowed, (result.exit_code, stderr)
    if result.exit_code == 2:
        errors = [line for line in stderr.splitlines() if line.startswith("error: ")]
        assert len(errors) == 1, stderr
        ran = "summary: " in stderr  # an output failed while the run went on to its end
        assert ran or stderr.splitlines() == errors, stderr
    for path in inputs:
        assert place.digest(path) == place.digests[path], f"input {path} was modified"


#: No shrinking: a run is slow to repeat, and the failing example is printed as drawn.
SETTINGS = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                    phases=[Phase.explicit, Phase.generate],
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(data=st.data())
def test_every_run_option_works_or_is_one_line_and_status_2(place, data):
    args = bounded(data.draw(arguments("run", place), label="options"),
                   data.draw(st.booleans(), label="simulated"))
    with contextlib.chdir(place.root):  # relative outputs ('local', '0.5') land there
        result = invoke("run", place.program, *args)
    try:
        assert_clean(result, place, allowed=(0, 2), inputs=place.inputs(args))
    finally:
        place.reset()


@settings(SETTINGS, max_examples=30)
@given(data=st.data())
def test_every_check_option_and_file_works_or_is_one_line_and_status_2(place, data):
    file = data.draw(st.sampled_from([*place.paths(), "nope.lrp"]), label="FILE")
    args = data.draw(arguments("check", place), label="options")
    with contextlib.chdir(place.root):
        result = invoke("check", file, *args)
    assert_clean(result, place, allowed=(0, 1, 2), inputs=[place.program, place.world])


def test_the_property_reaches_every_option():
    """A new option joins the property test by itself; this says which ones it drew from."""
    names = {p.name for p in command_options("run")}
    assert {"delay", "ticks", "duration", "until", "trace", "plot", "speed", "seed",
            "world_file", "sim_world", "clock", "watch"} <= names
    assert {p.name for p in command_options("check")} >= {"strict"}
