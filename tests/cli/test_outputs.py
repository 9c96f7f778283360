"""Outputs are checked before anything runs: none may be an input or another output (by
path or inode), and each must be writable and of a supported format (issue 6, part A)."""

from __future__ import annotations

import os

import pytest

from lrp.cli.outfile import same_file
from lrp.cli.outputs import Input, Output, check_outputs

from .helpers import BLINK, invoke

pytestmark = pytest.mark.skipif(os.name != "posix", reason="links and /dev/full")


def only_error(result) -> str:
    """The one stderr line of a refused command (exit status 2)."""
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    return lines[0]


@pytest.mark.parametrize("alias", ["same", "dot", "symlink", "hardlink"])
def test_a_trace_onto_the_program_is_refused_and_the_program_kept(write, tmp_path, alias):
    program = write(BLINK)
    target = {"same": program, "dot": tmp_path / "." / program.name,
              "symlink": tmp_path / "link.lrp", "hardlink": tmp_path / "hard.lrp"}[alias]
    if alias == "symlink":
        target.symlink_to(program)
    elif alias == "hardlink":
        os.link(program, target)
    line = only_error(invoke("run", program, "--clock", "manual", "--ticks", "3",
                             "--trace", target))
    assert f"is the program '{program}': writing it would destroy it" in line
    assert program.read_text() == BLINK


def test_a_watched_trace_onto_the_program_is_refused_before_watching(write):
    program = write(BLINK)
    result = invoke("run", program, "--watch", "--ticks", "1", "--trace", program)
    assert "is the program" in only_error(result)
    assert program.read_text() == BLINK


def test_an_output_onto_the_world_file_is_refused(write, tmp_path):
    world = write("name = 'w'\n[arena]\nsize = [500, 500]\n", "w.toml")
    before = world.read_text()
    line = only_error(invoke("run", write(BLINK), "--world", world, "--ticks", "1",
                             "--plot", world.with_suffix(".png"), "--trace", world))
    assert f"is the world file '{world}'" in line
    assert world.read_text() == before


def test_two_outputs_onto_one_file_are_refused(write, tmp_path):
    out = tmp_path / "x.png"
    line = only_error(invoke("run", write(BLINK), "--sim", "line", "--ticks", "1",
                             "--trace", out, "--plot", out))
    assert "'--plot'" in line and "is also the file of --trace" in line
    assert not out.exists()


@pytest.mark.parametrize(("value", "fragment"), [
    ("run", "'run' has no extension, so its format is unknown: use one of "),
    ("", "the path is empty: give a file name"),
    ("run.txt", "unsupported format '.txt': use one of "),
    ("/proc/x.png", "cannot write '/proc/x.png': "),
    ("{tmp}/no/run.png", "there is no folder '{tmp}/no'"),
    ("{tmp}", "'{tmp}' is a directory: give a file name in it"),
    ("{tmp}/file.lrp/run.png", "'{tmp}/file.lrp' is not a folder"),
])
def test_a_plot_that_cannot_be_written_is_refused_before_the_run(write, tmp_path, value,
                                                                  fragment):
    write("x", "file.lrp")
    value, fragment = (s.replace("{tmp}", str(tmp_path)) for s in (value, fragment))
    line = only_error(invoke("run", write(BLINK), "--sim", "line", "--ticks", "1",
                             "--plot", value))
    assert "'--plot'" in line and fragment in line
    assert "summary" not in line
    assert "png" in line or "format" not in fragment


@pytest.mark.parametrize(("value", "fragment"), [
    ("", "the path is empty"),
    ("/proc/trace.jsonl", "cannot write '/proc/trace.jsonl': "),
    ("{tmp}/no/t.jsonl", "there is no folder '{tmp}/no'"),
    ("{tmp}/", "is a directory"),
])
def test_a_trace_that_cannot_be_written_is_refused_before_the_run(write, tmp_path, value,
                                                                   fragment):
    value, fragment = (s.replace("{tmp}", str(tmp_path)) for s in (value, fragment))
    line = only_error(invoke("run", write(BLINK), "--clock", "manual", "--ticks", "1",
                             "--trace", value))
    assert "'--trace'" in line and fragment in line


def test_every_matplotlib_format_is_accepted(write, tmp_path):
    from lrp.cli.simulated import plot_formats

    formats = plot_formats()
    assert {"png", "svg", "pdf"} <= set(formats)
    for name in ("run.PNG", "run.svg", "run.pdf"):
        check_outputs([Output("--plot", str(tmp_path / name), formats)], [])
    assert list(tmp_path.iterdir()) == []  # the check writes nothing


def test_an_existing_output_is_checked_without_being_changed(tmp_path):
    out = tmp_path / "old.jsonl"
    out.write_text("earlier trace\n")
    check_outputs([Output("--trace", str(out))], [Input("the program", str(tmp_path / "p"))])
    assert out.read_text() == "earlier trace\n"


def test_same_file_compares_paths_and_inodes(tmp_path):
    first = tmp_path / "a"
    first.write_text("a")
    os.link(first, tmp_path / "b")
    (tmp_path / "c").symlink_to(first)
    assert same_file(str(first), str(tmp_path / "b"))
    assert same_file(str(first), str(tmp_path / "c"))
    assert same_file(str(tmp_path / "new"), str(tmp_path / "." / "new"))
    assert not same_file(str(first), str(tmp_path / "new"))


def test_a_failed_plot_write_keeps_the_earlier_plot(tmp_path):
    from lrp.cli.outfile import replace_atomically

    plot = tmp_path / "run.png"
    plot.write_bytes(b"earlier")

    def half_written(path):
        path.write_bytes(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        replace_atomically(plot, half_written)
    assert plot.read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.png"]
    replace_atomically(plot, lambda path: path.write_bytes(b"new"))
    assert plot.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.png"]
