"""SIGTERM stops a run like Ctrl-C, and no signal interrupts the shutdown that follows: the
trace, the plot and the summary are always finished (issue 6, part A). Real signals."""

from __future__ import annotations

import json
import os
import signal
import time

import pytest

import lrp
from lrp.cli import run_command
from lrp.cli.runner import no_pacing
from lrp.cli.signals import Stop, StopSignals

from .helpers import BLINK, invoke
from .test_process import WAIT_S, Process

pytestmark = pytest.mark.skipif(os.name != "posix", reason="POSIX signals")

FOLLOWER = "(machine m (state a (running [motors.forward(1)])))\n(spawn m a)\n"


def kill_self(number: int) -> None:
    """Send a real signal to this process and let Python run its handler."""
    os.kill(os.getpid(), number)
    for _ in range(100):  # the handler runs at the next check of the eval loop
        time.sleep(0.001)


def test_sigterm_inside_a_step_ends_the_run_like_ctrl_c(write):
    program = write("(machine m (state a (running [__import__('os').kill("
                    "__import__('os').getpid(), 15)])))\n(spawn m a)\n")
    result = invoke("run", program, "--clock", "manual", "--ticks", "100")
    assert result.exit_code == 0
    assert "summary: terminated (SIGTERM)" in result.stderr
    assert "  steps              0" in result.stderr


class SlowRobot:
    """A backend whose close (where the simulator writes its plot) gets a second Ctrl-C and
    a SIGTERM while it works."""

    def __init__(self) -> None:
        self.clock = lrp.ManualClock()
        self.closed = False

    def setup(self) -> None:
        pass

    def bindings(self) -> dict[str, object]:
        return {}

    def on_record(self, record: object) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        self.clock.advance(dt_ms)

    def summary(self) -> list[tuple[str, str]]:
        return [("robot", "slow")]

    def close(self) -> None:
        kill_self(signal.SIGINT)
        kill_self(signal.SIGTERM)
        self.closed = True


def test_signals_during_the_shutdown_do_not_abort_it(write, tmp_path, monkeypatch, capfd):
    robot = SlowRobot()
    monkeypatch.setattr(run_command, "make_backend", lambda *args: (robot, 10.0, no_pacing()))
    trace = tmp_path / "trace.jsonl"
    program = write("(machine m (state a (running [__import__('os').kill("
                    "__import__('os').getpid(), 2)])))\n(spawn m a)\n")
    result = invoke("run", program, "--ticks", "5", "--trace", trace)
    assert result.exit_code == 0
    assert robot.closed
    assert "summary: interrupted (Ctrl-C)" in result.stderr
    assert "  robot              slow" in result.stderr
    notes = capfd.readouterr().err
    assert "SIGINT received: still finishing the run (trace, plot, summary)" in notes
    assert "SIGTERM received: still finishing the run" in notes
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert [r["kind"] for r in records] == ["spawn", "enter", "summary"]
    assert records[-1]["reason"] == "interrupted (Ctrl-C)"


def test_the_handlers_are_restored_after_an_in_process_run(write):
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    assert invoke("run", write(BLINK), "--clock", "manual", "--ticks", "2").exit_code == 0
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_only_the_first_signal_stops():
    with StopSignals() as signals:
        with pytest.raises(Stop) as stopped:
            kill_self(signal.SIGTERM)
        assert stopped.value.reason == "terminated (SIGTERM)"
        kill_self(signal.SIGINT)  # shutting down now: only noted
        assert signals.ignored == 1


def finish(process: Process) -> int:
    """Wait for the process to end; its status, with all of stderr in `process.seen`."""
    status = process.popen.wait(timeout=WAIT_S * 3)
    process._reader.join(timeout=WAIT_S)
    while (line := process.lines.get_nowait()) is not None:
        process.seen.append(line)
    return status


def read_trace(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_sigterm_stops_a_simulated_run_with_summary_trace_and_plot(write, tmp_path):
    plot, trace = tmp_path / "run.png", tmp_path / "trace.jsonl"
    process = Process("run", write(FOLLOWER), "--sim", "line", "--speed", "1",
                      "--plot", plot, "--trace", trace)
    try:
        process.expect("m: spawned in a")
        process.popen.send_signal(signal.SIGTERM)
        status = finish(process)
    finally:
        process.close()
    assert status == 0
    assert "summary: terminated (SIGTERM)" in process.seen
    assert plot.read_bytes().startswith(b"\x89PNG")
    assert read_trace(trace)[0]["kind"] == "spawn"  # printed, so traced
    assert not any("Traceback" in line for line in process.seen)


def test_a_storm_of_signals_cannot_abort_the_shutdown(write, tmp_path):
    """Ctrl-C, then SIGINT and SIGTERM over and over until the process is gone: the run
    still ends with status 0, its summary, a complete trace and the plot."""
    plot, trace = tmp_path / "run.png", tmp_path / "trace.jsonl"
    process = Process("run", write(FOLLOWER), "--sim", "line", "--speed", "1",
                      "--plot", plot, "--trace", trace)
    sent = 0
    try:
        process.expect("m: spawned in a")
        deadline = time.monotonic() + WAIT_S * 3
        while process.popen.poll() is None and time.monotonic() < deadline:
            process.popen.send_signal((signal.SIGINT, signal.SIGTERM)[sent % 2])
            sent += 1
            time.sleep(0.005)
        status = finish(process)
    finally:
        process.close()
    assert sent >= 1
    assert status == 0, process.seen
    assert "summary: interrupted (Ctrl-C)" in process.seen
    assert not any("Traceback" in line or "Aborted" in line for line in process.seen)
    assert plot.read_bytes().startswith(b"\x89PNG")
    records = read_trace(trace)
    assert records[-1]["kind"] == "summary"  # the trace was finished
    assert records[-1]["reason"] == "interrupted (Ctrl-C)"
