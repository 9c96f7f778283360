"""``python -m lrp`` as a real process: runs, syntax errors, --watch on a real file, Ctrl-C.

Waits are bounded: each waits for one expected line of stderr, with a deadline generous enough
for a loaded machine (a process's start alone can take seconds there).
"""

from __future__ import annotations

import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from .helpers import BLINK, CI_ENV, lrp_process

WAIT_S = 60.0  # the most a single expected line may take; they normally take milliseconds

pytestmark = pytest.mark.skipif(os.name != "posix", reason="sends SIGINT")


class Process:
    """``python -m lrp ARGS`` running in the background, its stderr read line by line."""

    def __init__(self, *args: object) -> None:
        self.popen = subprocess.Popen(
            [sys.executable, "-m", "lrp", *map(str, args)], stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=CI_ENV,
        )
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.seen: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.popen.stderr is not None
        for line in self.popen.stderr:
            self.lines.put(line.rstrip("\n"))
        self.lines.put(None)

    def expect(self, fragment: str) -> str:
        """The first new stderr line containing `fragment` (fails after WAIT_S)."""
        while True:
            try:
                line = self.lines.get(timeout=WAIT_S)
            except queue.Empty:
                pytest.fail(f"no line with {fragment!r} within {WAIT_S} s; saw {self.seen}")
            if line is None:
                pytest.fail(f"stderr ended without {fragment!r}; saw {self.seen}")
            self.seen.append(line)
            if fragment in line:
                return line

    def interrupt(self) -> int:
        """Send SIGINT (Ctrl-C); the exit status."""
        self.popen.send_signal(signal.SIGINT)
        try:
            status = self.popen.wait(timeout=WAIT_S)
        finally:
            self.popen.kill()
        self._reader.join(timeout=WAIT_S)
        while (line := self.lines.get_nowait()) is not None:
            self.seen.append(line)
        return status

    def close(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait(timeout=WAIT_S)
        for stream in (self.popen.stdout, self.popen.stderr):
            if stream is not None:
                stream.close()


def rewrite(path: Path, text: str) -> None:
    """Save the way editors do: write a temporary file, then rename it over the original."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def test_run_with_ticks_on_the_manual_clock(write):
    done = lrp_process("run", write(BLINK), "--clock", "manual", "--ticks", "20")
    assert done.returncode == 0
    assert "[   0.100 s] blink: off -> done (t-done)" in done.stderr
    assert "summary: --ticks 20 reached" in done.stderr
    assert "Traceback" not in done.stderr


def test_run_until_in_a_real_process(write, tmp_path):
    trace = tmp_path / "trace.jsonl"
    done = lrp_process("run", write(BLINK), "--clock", "manual", "--until", "blink/done",
                       "--trace", trace)
    assert done.returncode == 0
    assert "summary: blink/done became active" in done.stderr
    lines = trace.read_text().splitlines()
    assert '"to": "done"' in lines[-3]
    assert '"kind": "summary", "reason": "blink/done became active"' in lines[-1]


def test_run_reports_a_syntax_error_with_its_position_and_exits_1(write):
    path = write("(machine m\n  (state a (running [1 +]))\n")
    done = lrp_process("run", path)
    assert done.returncode == 1
    assert done.stderr.startswith(f"{path}:2:25: error: Python SyntaxError in block:")
    assert "Traceback" not in done.stderr


def test_ctrl_c_stops_a_run_with_status_0_and_a_summary(write):
    process = Process("run", write(BLINK), "--delay", "5")
    try:
        process.expect("blink: spawned in on")
        assert process.interrupt() == 0
    finally:
        process.close()
    assert "summary: interrupted (Ctrl-C)" in process.seen
    assert not any("Traceback" in line for line in process.seen)


WATCH_RESTARTS = {
    "paper": ("restarted: the onentry of active state 'm/b' changed", "m/a"),
    "local": ("reentered m: the onentry of active state 'm/b' changed", "m/b"),
}


@pytest.mark.parametrize("policy", ["paper", "local"])
def test_watch_applies_saved_edits_and_keeps_the_last_good_program(write, policy):
    path = write("(machine m\n  (state a))\n(spawn m a)\n")
    process = Process("run", path, "--watch", "--delay", "5", "--update-policy", policy)
    try:
        # On a loaded machine the watch may take longer than the 5 s `start()` waits for:
        # the run then says "warning: watching PATH is slow to start" instead. Nothing is
        # lost (the watcher re-reads the file once it is in place), so either line will do;
        # waiting for "for changes" only made this test fail under load.
        process.expect(f"watching {path}")
        rewrite(path, "(machine m\n  (state a)\n  (state b)\n  (eps a -> b go))\n(spawn m a)\n")
        assert process.expect("update applied:").endswith("update applied: +2 -0 ~0, continued")
        assert process.expect("+ state m/b") == "    + state m/b"
        process.expect("m: a -> b (go)")
        rewrite(path, "(machine m\n  (state a)\n  (state b\n")
        assert process.expect("update not applied:").endswith(
            f"update not applied: {path}:3:3: error: unclosed '(' of this state 'b': the "
            "file ends before its ')'"
        )
        process.expect("(still running the last good program)")
        rewrite(path, "(machine m\n  (state a)\n  (state b (onentry [x = 1])))\n(spawn m a)\n")
        restart, active = WATCH_RESTARTS[policy]
        assert process.expect("update applied:").endswith(f"update applied: +0 -1 ~1, {restart}")
        assert process.interrupt() == 0
    finally:
        process.close()
    assert "summary: interrupted (Ctrl-C)" in process.seen, process.seen
    assert f"  active states      {active}" in process.seen, process.seen
    assert not any("Traceback" in line for line in process.seen)


def test_nothing_waits_for_input_under_ci(write):
    """With CI=true and a stdin that never ends, a run and a check still finish."""
    path = write(BLINK)
    for args in (["run", path, "--clock", "manual", "--ticks", "5"], ["check", path]):
        popen = subprocess.Popen(
            [sys.executable, "-m", "lrp", *map(str, args)], stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=CI_ENV,
        )
        try:
            assert popen.wait(timeout=WAIT_S) == 0
        finally:
            popen.kill()
            popen.wait()
            assert popen.stdin is not None
            popen.stdin.close()


def test_version_and_help():
    assert lrp_process("--version").stdout == "lrp, version 0.1.0\n"
    done = lrp_process("--help")
    assert done.returncode == 0
    assert re.search(r"\n  run +Run FILE on the bare interpreter", done.stdout)
    assert re.search(r"\n  sim-node +Run the simulator as a ROS node", done.stdout)


def test_a_block_that_never_returns_is_reported_while_it_runs_and_named_in_the_summary(tmp_path):
    path = tmp_path / "hang.lrp"
    path.write_text("(machine m\n  (state a (running [while True: pass])))\n(spawn m a)\n")
    trace = tmp_path / "hang.jsonl"
    process = Process("run", path, "--block-timeout", "0", "--trace", trace)
    try:
        warning = process.expect("slow block")
        assert warning.startswith(f"{path}:2:21: warning: slow block: running of state 'a' "
                                  "(line 2) has been busy for ")
        assert warning.endswith("and has not returned (budget 500 ms) [instance m]")
        assert process.interrupt() == 0
    finally:
        process.close()
    [summary] = [line for line in process.seen if line.startswith("  running block")]
    assert summary.split()[2:9] == ["running", "of", "state", "'a'", "at", "line", "2"]
    assert "[instance m], for " in summary
    assert not any("Traceback" in line for line in process.seen)
    traced = [json.loads(line) for line in trace.read_text().splitlines()]
    [slow] = [r for r in traced if r["kind"] == "message" and "slow block" in r["message"]]
    assert slow["severity"] == "warning" and slow["message"] == warning
