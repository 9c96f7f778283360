"""``lrp run`` on the built-in simulator: worlds, steps of 10 ms, --until, --plot, the summary."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from .helpers import CI_ENV, invoke

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FORWARD = "(machine m (state go (running [motors.forward(1)])))\n(spawn m go)\n"
TINY_WORLD = """\
name = "tiny"
[arena]
size = [1000, 1000]
[robot]
start = { x = 500, y = 500, theta = 0 }
"""


def summary(stderr: str) -> dict[str, str]:
    lines = stderr.split("summary: ", 1)[1].splitlines()[1:]
    return dict(line.strip().split("  ", 1) for line in lines if line.startswith("  "))


def test_each_step_is_10_ms_of_simulated_time_and_the_devices_are_bound(write):
    result = invoke("run", write(FORWARD), "--sim", "line", "--speed", "max", "--ticks", "50")
    assert result.exit_code == 0
    facts = {key: value.strip() for key, value in summary(result.stderr).items()}
    assert facts["simulated time"] == "0.500 s"
    assert facts["interpreter time"] == "0.500 s"
    assert facts["world"] == "line"
    assert facts["notifications"] == "0"
    assert facts["distance"] == "50.0 mm"


def test_a_world_file(write):
    world = write(TINY_WORLD, "tiny.toml")
    result = invoke("run", write(FORWARD), "--world", world, "--speed", "max", "--ticks", "100")
    assert result.exit_code == 0
    facts = summary(result.stderr)
    assert facts["world"].strip() == "tiny"
    assert facts["final pose"].strip() == "x=600.0 mm, y=500.0 mm, heading=0.0 deg"


def test_the_line_follower_reaches_the_end_and_plots_its_trajectory(tmp_path):
    plot = tmp_path / "run.png"
    result = invoke("run", EXAMPLES / "line_follower.lrp", "--sim", "line", "--speed", "max",
                    "--until", "follower/end", "--plot", plot, "-q")
    assert result.exit_code == 0
    assert "summary: follower/end became active" in result.stderr
    facts = summary(result.stderr)
    assert float(facts["distance"].split()[0]) > 5000
    assert int(facts["transitions fired"]) > 10
    assert plot.read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize(("args", "line"), [
    (["--sim", "lin"], "error: no built-in world 'lin' (did you mean 'line'?) (built-in: "),
    (["--world", "{tmp}/missing.toml"], "error: cannot read '{tmp}/missing.toml': no such file"),
    (["--world", "{tmp}/bad.toml"], "error: {tmp}/bad.toml:2:7: TOML syntax error: "),
    (["--world", "{tmp}/latin1.toml"],
     "error: cannot read '{tmp}/latin1.toml': not UTF-8 text (byte 0xe9 at line 1, column 12)"),
    (["--sim", "line", "--plot", "{tmp}/no/plot.png"],
     "error: Invalid value for '--plot': cannot write '{tmp}/no/plot.png': there is no folder "
     "'{tmp}/no'"),
])
def test_unusable_worlds_and_outputs_give_one_line_and_status_2(write, tmp_path, args, line):
    write("name = 'bad'\n[arena\n", "bad.toml")
    write(b"name = 'caf\xe9'\n", "latin1.toml")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    result = invoke("run", write(FORWARD), *args, "--ticks", "1")
    assert result.exit_code == 2
    assert len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith(line.replace("{tmp}", str(tmp_path)))


def test_only_a_simulated_run_loads_the_simulator():
    code = ("import sys; from lrp.cli import main; "
            "print(sorted(m for m in ('lrp.sim', 'numpy', 'matplotlib', 'watchfiles') "
            "if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=CI_ENV, timeout=30, check=True)
    assert done.stdout.strip() == "[]"


def test_the_issue_acceptance_command_traces_bumpturn_then_end(tmp_path):
    """`lrp run examples/line_follower.lrp --sim line --speed max --duration 600 --trace`."""
    trace = tmp_path / "out.jsonl"
    result = invoke("run", EXAMPLES / "line_follower.lrp", "--sim", "line", "--speed", "max",
                    "--duration", "600", "--trace", trace, "-q")
    assert result.exit_code == 0
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    fired = [r for r in records if r["kind"] == "transition"]
    names = [r["name"] for r in fired]
    first_end = names.index("t-end")
    assert names.count("t-bumpturn") == 1 and names.index("t-bumpturn") < first_end
    assert names[names.index("t-bumpturn") + 1] == "t-bumplook"
    assert fired[first_end]["time"] < 600_000
    # Resting against the second box, the wildcard (on ending *-> end) re-enters end.
    assert set(names[first_end:]) == {"t-end"}
    assert all(r["instance"] == "follower" for r in fired if r["name"] == "t-end")
