"""Outputs that fail while being written (a full disk, a closed pipe) end in one line and
status 2, never a traceback (issue 6, part A). Real processes, real /dev/full, real pipes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from .helpers import BLINK, CI_ENV

pytestmark = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")

#: 2,000 errors: about 300 kB of output, far more than a pipe holds, so `lrp check` is
#: still writing when the reader exits after one line.
MANY_ERRORS = "(machine m (state a)\n" + "".join(
    f"(on e{i} a -> a)\n" for i in range(2000)
) + ")\n(spawn m a)\n"


def lrp(*args: object, stdout=subprocess.PIPE, stderr=subprocess.PIPE):
    return subprocess.run([sys.executable, "-m", "lrp", *map(str, args)], stdout=stdout,
                          stderr=stderr, stdin=subprocess.DEVNULL, env=CI_ENV, timeout=60)


def test_check_onto_a_full_disk_is_one_line(write):
    with open("/dev/full", "w") as full:
        done = lrp("check", write(BLINK), stdout=full)
    assert done.returncode == 2
    assert done.stderr.decode() == (
        "error: cannot write the output: no space left on device\n"
    )


def test_help_onto_a_full_disk_is_one_line():
    with open("/dev/full", "w") as full:
        done = lrp("run", "--help", stdout=full)
    assert done.returncode == 2
    assert b"Traceback" not in done.stderr
    assert len(done.stderr.splitlines()) == 1


def test_check_into_a_closed_pipe_prints_no_broken_pipe_error(write):
    program = write(MANY_ERRORS)
    read_end, write_end = os.pipe()
    reader = subprocess.Popen(["head", "-n", "1"], stdin=read_end, stdout=subprocess.PIPE)
    os.close(read_end)
    try:
        done = lrp("check", program, stdout=write_end)
    finally:
        os.close(write_end)
    first, _ = reader.communicate(timeout=30)
    assert first.decode().startswith(f"{program}:2:5: error: unknown event 'e0'")
    assert done.returncode == 2
    assert b"BrokenPipeError" not in done.stderr and b"Traceback" not in done.stderr
    assert done.stderr.decode() == (
        "error: cannot write the output: broken pipe (the reader closed it)\n"
    )


def test_a_trace_onto_a_full_disk_stops_with_one_line_and_the_summary(write):
    done = lrp("run", write(BLINK), "--clock", "manual", "--ticks", "20", "-q",
               "--trace", "/dev/full")
    stderr = done.stderr.decode()
    assert done.returncode == 2
    assert "Traceback" not in stderr
    assert stderr.splitlines()[0] == (
        "error: cannot write trace '/dev/full': no space left on device; the trace stopped "
        "there"
    )
    assert "summary: --ticks 20 reached" in stderr


def test_a_trace_to_a_full_stdout_stops_with_one_line(write):
    with open("/dev/full", "w") as full:
        done = lrp("run", write(BLINK), "--clock", "manual", "--ticks", "20", "-q",
                   "--trace", "-", stdout=full)
    stderr = done.stderr.decode()
    assert done.returncode == 2
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert "error: cannot write trace '-': no space left on device" in stderr
    assert "summary: --ticks 20 reached" in stderr


def test_a_full_stderr_ends_the_run_quietly_with_status_2(write):
    with open("/dev/full", "w") as full:
        done = lrp("run", write(BLINK), "--clock", "manual", "--ticks", "20", stderr=full)
    assert done.returncode == 2
    assert done.stdout == b""


def test_a_full_stderr_for_a_usage_error_keeps_status_2(write):
    with open("/dev/full", "w") as full:
        done = lrp("run", write(BLINK), "--delay", "nan", stderr=full)
    assert done.returncode == 2


def test_a_trace_into_a_closed_pipe_stops_without_stopping_the_run(write):
    reader, writer = os.pipe()
    os.close(reader)
    try:
        done = lrp("run", write(BLINK), "--clock", "manual", "--ticks", "20", "-q",
                   "--trace", "-", stdout=writer)
    finally:
        os.close(writer)
    stderr = done.stderr.decode()
    assert done.returncode == 2
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    assert "error: cannot write trace '-': broken pipe" in stderr
    assert "summary: --ticks 20 reached" in stderr
