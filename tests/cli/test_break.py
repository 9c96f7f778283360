"""``lrp run --break``: a real process pauses at breakpoints and takes c, s, p NAME, q on
its standard input (a pipe, as a terminal would feed it).

Waits are bounded only so a broken build fails instead of hanging.
"""

from __future__ import annotations

import os
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from .helpers import CI_ENV, lrp_process

WAIT_S = 60.0
ROOT = Path(__file__).resolve().parents[2]

COUNTER = """\
(var n := [0])
(machine m
  (state a (running [n = n + 1]))
  (state b)
  (ontime 30 a -> b t-ab)
  (ontime 30 b -> a))
(spawn m a)
"""

pytestmark = pytest.mark.skipif(os.name != "posix", reason="pipes and a real process")


class Session:
    """``python -m lrp run ... --break ...`` with its stdin a pipe we type into."""

    def __init__(self, *args: object) -> None:
        self.popen = subprocess.Popen(
            [sys.executable, "-m", "lrp", "run", *map(str, args)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=CI_ENV,
        )
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.popen.stderr is not None
        for line in self.popen.stderr:
            self.lines.put(line.rstrip("\n"))
        self.lines.put(None)

    def expect(self, fragment: str) -> str:
        while True:
            try:
                line = self.lines.get(timeout=WAIT_S)
            except queue.Empty:
                pytest.fail(f"no line with {fragment!r}; saw {self.seen}")
            if line is None:
                pytest.fail(f"stderr ended without {fragment!r}; saw {self.seen}")
            self.seen.append(line)
            if fragment in line:
                return line

    def type(self, command: str) -> None:
        assert self.popen.stdin is not None
        self.popen.stdin.write(command + "\n")
        self.popen.stdin.flush()

    def finish(self) -> int:
        try:
            return self.popen.wait(timeout=WAIT_S)
        finally:
            if self.popen.poll() is None:
                self.popen.kill()
            for stream in (self.popen.stdin, self.popen.stdout, self.popen.stderr):
                if stream is not None:
                    stream.close()


def test_break_prints_where_it_stopped_and_obeys_p_s_c_q(write):
    path = write(COUNTER)
    session = Session(path, "--clock", "manual", "--break", "m/a", "--break", "t-ab")
    try:
        session.expect("breakpoint m/a: entered m/a (step 0); paused")
        session.expect("commands: c continue, s step, p NAME print a variable, q quit")
        session.type("p n")
        assert session.expect("n = ").endswith("n = 0")
        session.type("s")
        assert "step 1 at 0.010 s; active: m/a" in session.expect("step 1")
        session.type("p nothing")
        assert "no variable 'nothing' (globals: n)" in session.expect("no variable")
        session.type("x")
        session.expect("unknown command 'x'")
        session.type("c")
        hit = session.expect("breakpoint t-ab")
        assert "transition t-ab (a->b) in m" in hit
        session.type("p n")
        assert session.expect("n = ").endswith("n = 3")  # a ran in steps 1, 2 and 3
        session.type("q")
        session.expect("summary: quit at a breakpoint")
        session.expect("active states      m/b")
        assert session.finish() == 0
    finally:
        session.finish()


def test_the_line_follower_on_the_simulator_stops_at_its_bump_turn():
    program = ROOT / "examples" / "line_follower.lrp"
    session = Session(program, "--sim", "line", "--speed", "max",
                      "--break", "follower/looking", "--break", "t-bumpturn")
    try:
        session.expect("breakpoint follower/looking: entered follower/looking (step 0)")
        session.type("c")
        session.expect("breakpoint follower/looking")  # it lost the line and looks again
        session.type("p time")
        assert "follower/looking/lookalgo: time = 100" in session.expect("time = ")
        session.type("c")
        while True:  # looking again and again along the line, until the box
            line = session.expect("breakpoint ")
            if "t-bumpturn" in line:
                break
            session.type("c")
        assert "->bumpturn) in follower" in line
        session.type("p nobump")
        assert session.expect("nobump").endswith("nobump = False")  # its onentry ran
        session.type("q")
        session.expect("summary: quit at a breakpoint")
        assert session.finish() == 0
    finally:
        session.finish()


def test_end_of_input_at_a_breakpoint_ends_the_run(write):
    path = write(COUNTER)
    session = Session(path, "--clock", "manual", "--break", "t-ab")
    try:
        assert session.popen.stdin is not None
        session.popen.stdin.close()
        session.expect("breakpoint t-ab")
        session.expect("summary: end of input at a breakpoint")
        assert session.finish() == 0
    finally:
        session.finish()


def test_a_breakpoint_the_program_cannot_hit_is_one_line_and_exit_2(write):
    path = write(COUNTER)
    result = lrp_process("run", path, "--break", "m/c")
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "error: Invalid value for '--break': machine 'm' has no state 'c' "
        "(see 'lrp run --help')"
    ]


def _traced(path: Path) -> list[dict[str, object]]:
    import json

    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_trace_shows_the_hits_and_every_answer_typed_at_the_prompt(write, tmp_path):
    path = write(COUNTER)
    out = tmp_path / "trace.jsonl"
    session = Session(path, "--clock", "manual", "--break", "m/a", "--break", "t-ab",
                      "--trace", out)
    try:
        session.expect("breakpoint m/a: entered m/a (step 0); paused")
        for typed, seen in (("p n", "n = "), ("s", "step 1"), ("x", "unknown command"),
                            ("c", "breakpoint t-ab")):
            session.type(typed)
            session.expect(seen)
        session.type("q")
        session.expect("summary: quit at a breakpoint")
        assert session.finish() == 0
    finally:
        session.finish()
    trace = [o for o in _traced(out) if o["kind"] in ("breakpoint", "prompt")]
    shown = [(o["kind"], o.get("name"), o.get("input"), o.get("command"), o["step"])
             for o in trace]
    assert shown == [
        ("breakpoint", "m/a", None, None, 0),
        ("prompt", "n", "p n", "print", 0),
        ("prompt", None, "s", "step", 0),
        ("prompt", None, "x", "unknown", 1),
        ("prompt", None, "c", "continue", 1),
        ("breakpoint", "t-ab", None, None, 4),
        ("prompt", None, "q", "quit", 4),
    ]
    assert trace[1]["reply"] == "n = 0" and trace[1]["time"] == 0.0
    assert str(trace[3]["reply"]).startswith("unknown command 'x'")
    assert trace[5]["message"] == "transition t-ab (a->b) in m"
    kinds = [o["kind"] for o in _traced(out)]
    # the step typed at the prompt comes after the answer that took it, in order
    assert kinds.index("prompt") < kinds.index("summary") == len(kinds) - 1


def test_the_end_of_input_at_the_prompt_is_traced_as_a_quit(write, tmp_path):
    path = write(COUNTER)
    out = tmp_path / "trace.jsonl"
    session = Session(path, "--clock", "manual", "--break", "t-ab", "--trace", out)
    try:
        assert session.popen.stdin is not None
        session.popen.stdin.close()
        session.expect("summary: end of input at a breakpoint")
        assert session.finish() == 0
    finally:
        session.finish()
    (answer,) = [o for o in _traced(out) if o["kind"] == "prompt"]
    assert answer["input"] is None and answer["command"] == "quit"
    assert answer["reply"] == "end of input at a breakpoint"
