"""Files a command cannot use: one line naming the file and the problem, exit status 2."""

from __future__ import annotations

import errno
import os
import pathlib

import pytest

from .helpers import invoke, lrp_process

COMMANDS = [["run", "--clock", "manual", "--ticks", "1"], ["check"]]


def problems(tmp_path):
    """(path, expected line) for each way a file can be unusable."""
    directory = tmp_path / "folder.lrp"
    directory.mkdir()
    latin1 = tmp_path / "latin1.lrp"
    latin1.write_bytes(b"(machine m\n  (state caf\xe9))\n")
    return [
        (tmp_path / "missing.lrp", "no such file"),
        (directory, "it is a directory, not a file"),
        (latin1, "not UTF-8 text (byte 0xe9 at line 2, column 13)"),
    ]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_unusable_files_give_one_line_and_status_2(tmp_path, command):
    for path, problem in problems(tmp_path):
        result = invoke(command[0], path, *command[1:])
        assert result.exit_code == 2, path
        assert result.stderr == f"error: cannot read '{path}': {problem}\n"
        assert result.stdout == ""


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_an_unreadable_file(write, monkeypatch, command):
    path = write("(machine m (state a))\n")
    read_bytes = pathlib.Path.read_bytes

    def refuse(self: pathlib.Path) -> bytes:  # what chmod 0 does, also for root
        if self == path:
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return read_bytes(self)

    monkeypatch.setattr(pathlib.Path, "read_bytes", refuse)
    result = invoke(command[0], path, *command[1:])
    assert result.exit_code == 2
    assert result.stderr == f"error: cannot read '{path}': permission denied\n"


def test_a_fifo_is_refused_rather_than_waited_on(tmp_path):
    fifo = tmp_path / "pipe.lrp"
    os.mkfifo(fifo)
    result = invoke("check", fifo)
    assert result.exit_code == 2
    assert result.stderr == f"error: cannot read '{fifo}': not a regular file\n"


def test_a_byte_order_mark_is_accepted(write):
    path = write(b"\xef\xbb\xbf(machine m (state a))\n(spawn m a)\n")
    result = invoke("check", path)
    assert result.exit_code == 0


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_a_real_process_prints_no_traceback(tmp_path, command):
    for path, problem in problems(tmp_path):
        done = lrp_process(command[0], path, *command[1:])
        assert done.returncode == 2
        assert done.stderr == f"error: cannot read '{path}': {problem}\n"


def test_an_unwritable_trace_or_plot(write, tmp_path):
    program = write("(machine m (state a))\n(spawn m a)\n")
    missing = tmp_path / "no" / "out.jsonl"
    result = invoke("run", program, "--ticks", "1", "--trace", missing)
    assert result.exit_code == 2
    assert result.stderr == (
        f"error: Invalid value for '--trace': cannot write '{missing}': there is no folder "
        f"'{missing.parent}' (see 'main run --help')\n"
    )
    result = invoke("run", program, "--ticks", "1", "--trace", tmp_path)
    assert result.exit_code == 2
    assert result.stderr == (f"error: Invalid value for '--trace': '{tmp_path}' is a directory: "
                             "give a file name in it (see 'main run --help')\n")
