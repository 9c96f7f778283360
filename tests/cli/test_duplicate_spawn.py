"""A duplicate spawn is a warning in `lrp check` and in `lrp run` alike: the interpreter
ignores it and nothing fails (issue 6: it was an error notification at run time)."""

from __future__ import annotations

import json

from .helpers import invoke

TWICE = "(machine m (state a))\n(spawn m a)\n(spawn m a)\n"
NESTED_TWICE = """\
(machine outer
  (state s
    (machine inner (state x))
    (onentry (spawn inner x))
    (onentry (spawn inner x))))
(spawn outer s)
"""


def test_a_duplicate_top_level_spawn_is_a_warning_in_check_and_run(write, tmp_path):
    program = write(TWICE)
    checked = invoke("check", program)
    assert checked.exit_code == 0
    assert f"{program}:3:1: warning: machine 'm' is already spawned at top level" in \
        checked.stdout
    trace = tmp_path / "trace.jsonl"
    ran = invoke("run", program, "--clock", "manual", "--ticks", "1", "--trace", trace)
    assert ran.exit_code == 0
    assert f"{program}:3:1: warning: machine 'm' is already spawned at top level" in \
        ran.stderr
    [notice] = [r for r in map(json.loads, trace.read_text().splitlines())
                if r["kind"] == "notification"]
    assert (notice["notification"], notice["severity"]) == ("duplicate-spawn", "warning")


def test_a_duplicate_spawn_in_a_state_is_a_warning_in_check_and_run(write):
    program = write(NESTED_TWICE)
    checked = invoke("check", program)
    assert "warning: machine 'inner' is already spawned in state 's'" in checked.stdout
    ran = invoke("run", program, "--clock", "manual", "--ticks", "1")
    assert ": warning: machine 'inner' already runs in state 's'; this spawn is ignored" in \
        ran.stderr
