"""``lrp run`` in-process: limits, the log, the trace, --until, syntax errors and Ctrl-C."""

from __future__ import annotations

import json

import pytest

import lrp
from lrp.cli import run_command
from lrp.cli.report import Trace
from lrp.cli.runner import no_pacing

from .helpers import BLINK, invoke


def test_ticks_on_the_manual_clock_logs_transitions_and_a_summary(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--ticks", "8")
    assert result.exit_code == 0
    assert result.stderr.splitlines() == [
        "[   0.000 s] blink: spawned in on",
        "[   0.030 s] blink: on -> off (t-off)",
        "[   0.060 s] blink: off -> on (t-on)",
        "summary: --ticks 8 reached",
        "  interpreter time   0.080 s",
        "  steps              8",
        "  transitions fired  2",
        "  notifications      0",
        "  active states      blink/on",
    ]
    assert result.stdout == ""


def test_each_manual_step_advances_time_by_the_delay(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--delay", "30", "--ticks", "2")
    assert "[   0.030 s] blink: on -> off (t-off)" in result.stderr
    assert "  interpreter time   0.060 s" in result.stderr


def test_duration_stops_once_interpreter_time_has_passed(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--delay", "25",
                    "--duration", "0.1")
    assert result.exit_code == 0
    assert "summary: --duration 0.1 s reached" in result.stderr
    assert "  steps              4" in result.stderr


def test_the_real_clock_runs_a_few_ticks(write):
    result = invoke("run", write(BLINK), "--delay", "0", "--ticks", "3", "-q")
    assert result.exit_code == 0
    assert "  steps              3" in result.stderr


def test_until_stops_when_the_state_becomes_active(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--until", "blink/done")
    assert result.exit_code == 0
    lines = result.stderr.splitlines()
    assert "[   0.100 s] blink: off -> done (t-done)" in lines
    assert "summary: blink/done became active" in lines
    assert "  active states      blink/done" in lines


def test_until_a_nested_state(write):
    program = """
(machine outer
  (state s (machine inner (state a) (state b) (ontime 50 a -> b))
    (onentry (spawn inner a))))
(spawn outer s)
"""
    result = invoke("run", write(program), "--clock", "manual", "--until", "outer/s/inner/b")
    assert "summary: outer/s/inner/b became active" in result.stderr
    assert "  steps              6" in result.stderr


def test_until_a_state_the_program_lacks_is_a_usage_error(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--until", "blink/dne")
    assert result.exit_code == 2
    assert "machine 'blink' has no state 'dne' (did you mean 'done'?)" in result.stderr


@pytest.mark.parametrize("until", ["blink", "blink/", "a/b/c"])
def test_until_needs_a_state_path(write, until):
    result = invoke("run", write(BLINK), "--until", until)
    assert result.exit_code == 2
    assert "is not a state path: expected machine/state" in result.stderr


def test_trace_writes_one_json_object_per_record(write, tmp_path):
    trace = tmp_path / "out.jsonl"
    result = invoke("run", write(BLINK), "--clock", "manual", "--ticks", "5", "--trace", trace)
    assert result.exit_code == 0
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert records[:2] == [
        {"time": 0.0, "kind": "spawn", "instance": "blink", "state": "on"},
        {"time": 0.0, "kind": "enter", "instance": "blink", "state": "on"},
    ]
    transition = next(r for r in records if r["kind"] == "transition")
    assert transition == {"time": 30.0, "kind": "transition", "instance": "blink",
                          "name": "t-off", "from": "on", "to": "off"}
    assert [r["kind"] for r in records] == [
        "spawn", "enter", "exit", "transition", "enter", "summary"
    ]
    assert records[-1] == {
        "time": 50.0, "kind": "summary", "reason": "--ticks 5 reached",
        "items": {"interpreter time": "0.050 s", "steps": "5", "transitions fired": "1",
                  "notifications": "0", "active states": "blink/off"},
    }


def test_trace_to_stdout(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--ticks", "1", "--trace", "-")
    assert [json.loads(line)["kind"] for line in result.stdout.splitlines()] == [
        "spawn", "enter", "summary"]


def test_notifications_use_the_compiler_format_and_the_trace(write, tmp_path):
    program = """\
(machine m
  (state a (running [motors.forward(1)])))
(spawn m a)
"""
    trace = tmp_path / "out.jsonl"
    path = write(program)
    result = invoke("run", path, "--clock", "manual", "--ticks", "3", "--trace", trace)
    assert result.exit_code == 0
    assert (f"{path}:2:22: error: NameError: name 'motors' is not defined "
            "(in running of state 'a') [instance m]") in result.stderr.splitlines()
    assert "  notifications      1" in result.stderr
    [notification] = [json.loads(line) for line in trace.read_text().splitlines()
                      if '"notification"' in line]
    assert notification["notification"] == "unknown-name"
    assert (notification["instance"], notification["line"], notification["column"]) == (
        "m", 2, 22)


def test_verbose_logs_entries_and_exits_quiet_only_the_summary(write):
    path = write(BLINK)
    verbose = invoke("run", path, "--clock", "manual", "--ticks", "4", "-v").stderr
    assert "[   0.030 s] blink: exit on" in verbose
    assert "[   0.030 s] blink: enter off" in verbose
    quiet = invoke("run", path, "--clock", "manual", "--ticks", "4", "-q").stderr
    assert quiet.splitlines()[0] == "summary: --ticks 4 reached"


def test_a_syntax_error_is_shown_with_its_position_and_exits_1(write):
    path = write("(machine m\n  (state a)\n  (on e a -> ))\n")
    result = invoke("run", path, "--clock", "manual", "--ticks", "1")
    assert result.exit_code == 1
    assert result.stderr == (
        f"{path}:3:14: error: expected the target state after the arrow, got ')'\n"
        "      (on e a -> ))\n"
        "                 ^\n"
    )


def test_ctrl_c_in_a_block_stops_cleanly_with_status_0(write):
    program = "(machine m (state a) (state b (running [raise KeyboardInterrupt])) (eps a -> b))" \
              "\n(spawn m a)\n"
    result = invoke("run", write(program), "--clock", "manual")
    assert result.exit_code == 0
    assert "summary: interrupted (Ctrl-C)" in result.stderr
    assert "  steps              1" in result.stderr
    assert "Traceback" not in result.output


@pytest.mark.parametrize(("args", "message"), [
    (["--ticks", "1", "--duration", "1"], "--ticks and --duration exclude each other"),
    (["--speed", "2"], "--speed need(s) the simulator"),
    (["--plot", "x.png", "--seed", "3"], "--plot, --seed need(s) the simulator"),
    (["--sim", "line", "--world", "w.toml"], "--sim and --world exclude each other"),
    (["--sim", "line", "--delay", "5"], "--delay does not apply with the simulator"),
    (["--sim", "line", "--clock", "manual"], "--clock does not apply with the simulator"),
    (["--sim", "line", "--speed", "fast"], "expected a number from 0.001 to 1e+06, or 'max', "
                                           "got 'fast'"),
    (["--sim", "line", "--speed", "0"], "expected a number from 0.001 to 1e+06, or 'max', "
                                        "got '0'"),
    (["--ticks", "-1"], "--ticks"),
])
def test_conflicting_or_bad_options_are_usage_errors(write, args, message):
    result = invoke("run", write(BLINK), *args)
    assert result.exit_code == 2
    assert message in result.stderr


class FakeRobot:
    """A backend that records how `lrp run` drives it."""

    def __init__(self) -> None:
        self.clock = lrp.ManualClock()
        self.calls: list[str] = []
        self.said: list[str] = []

    def setup(self) -> None:
        self.calls.append("setup")

    def bindings(self) -> dict[str, object]:
        self.calls.append("bindings")
        return {"say": self.said.append}

    def on_record(self, record: object) -> None:
        if isinstance(record, lrp.Record) and record.kind == "transition":
            self.calls.append(f"record {record.target}")

    def after_step(self, dt_ms: float) -> None:
        self.calls.append(f"after_step {dt_ms:g}")
        self.clock.advance(dt_ms)

    def summary(self) -> list[tuple[str, str]]:
        return [("robot", "fake")]

    def close(self) -> None:
        self.calls.append("close")


@pytest.mark.parametrize("interrupt", [False, True])
def test_the_backend_lifecycle(write, monkeypatch, interrupt):
    robot = FakeRobot()
    monkeypatch.setattr(run_command, "make_backend", lambda *args: (robot, 10.0, no_pacing()))
    stop = "raise KeyboardInterrupt" if interrupt else "pass"
    program = f"""
(machine m
  (state a (onentry [say("hello")]))
  (state b (running [{stop}]))
  (eps a -> b))
(spawn m a)
"""
    result = invoke("run", write(program), "--ticks", "2")
    assert result.exit_code == 0
    assert robot.said == ["hello"]
    steps = ["after_step 10"] if interrupt else ["after_step 10", "after_step 10"]
    assert robot.calls == ["setup", "bindings", "record b", *steps, "close"]
    assert "  robot              fake" in result.stderr


def test_with_watch_an_until_state_that_is_missing_only_warns(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--ticks", "2", "--watch",
                    "--until", "blink/later")
    assert result.exit_code == 0
    assert result.stderr.startswith(
        "warning: --until: machine 'blink' has no state 'later'; its states: on, off, done\n"
    )
    assert "summary: --ticks 2 reached" in result.stderr


def test_a_trace_that_cannot_be_written_stops_without_stopping_the_run():
    class Full:
        def write(self, text: str) -> int:
            raise OSError(28, "No space left on device")

        def flush(self) -> None:
            pass

    trace = Trace(Full(), "out.jsonl")  # type: ignore[arg-type]
    trace(lrp.Record("enter", 0.0, "m", state="a"))
    trace(lrp.Record("exit", 1.0, "m", state="a"))
    assert trace.problem == ("error: cannot write trace 'out.jsonl': no space left on device; "
                             "the trace stopped there")


def test_update_policy_is_an_option_of_run_and_edit():
    from lrp.cli import edit_command

    for command in (run_command.run, edit_command.edit):
        option = next(p for p in command.params if p.name == "update_policy")
        assert option.default == "local"
        assert list(option.type.choices) == ["local", "paper"]  # type: ignore[attr-defined]


def test_the_run_freezes_what_start_up_built_and_unfreezes_it_when_it_ends(write, tmp_path):
    # The cyclic collector skips start-up's objects while the run goes on (a --speed max
    # step makes garbage that sets off collections), and is given them back afterwards.
    import gc

    seen = tmp_path / "frozen.txt"
    program = write(f"""\
(machine m
  (state s (onentry [
    __import__("pathlib").Path({str(seen)!r}).write_text(str(__import__("gc").get_freeze_count()))])))
(spawn m s)
""")
    assert gc.get_freeze_count() == 0
    result = invoke("run", program, "--clock", "manual", "--ticks", "2")
    assert result.exit_code == 0, result.stderr
    assert int(seen.read_text()) > 1000  # the modules, the program, the run's parts
    assert gc.get_freeze_count() == 0
