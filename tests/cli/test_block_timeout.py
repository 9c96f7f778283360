"""``lrp run --block-timeout MS``: a runaway block is interrupted (by default after 2 s),
reported like any failing block, and the run goes on to its limit."""

from __future__ import annotations

from .helpers import invoke, lrp_process

SPIN = """\
(var laps := [0])
(machine m (state s (running [
laps = laps + 1
while laps > 0:
    pass])))
(spawn m s)
"""


def test_a_runaway_block_is_interrupted_each_step_and_the_run_ends(write):
    path = write(SPIN)
    result = lrp_process("run", path, "--clock", "manual", "--ticks", "3",
                         "--block-timeout", "50", timeout=120)
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if "interrupted" in line]
    assert len(lines) == 3
    assert lines[0].startswith(f"{path}:4:")
    assert "error: interrupted: running of state 's' (line 4) was stopped: it ran for" in lines[0]
    assert "longer than the block timeout (50 ms) [instance m]" in lines[0]
    assert "summary: --ticks 3 reached" in result.stderr


def test_the_default_is_two_seconds_and_zero_turns_it_off():
    help_text = invoke("run", "--help").output
    assert "--block-timeout MS" in help_text and "[default: 2000]" in help_text
    assert "--block-timeout MS" in invoke("edit", "--help").output


def test_numbers_out_of_range_are_usage_errors(write):
    path = write(SPIN)
    result = invoke("run", path, "--block-timeout", "-1")
    assert result.exit_code == 2 and "--block-timeout" in result.output
    result = invoke("run", path, "--block-timeout", "nan")
    assert result.exit_code == 2


def test_zero_runs_without_a_watchdog(write):
    """A block that works for a while (millions of loop turns) is left alone with 0 and
    interrupted with a 1 ms timeout."""
    path = write("(machine m (state s (onentry [\nfor _ in range(3_000_000):\n    pass])))"
                 "\n(spawn m s)\n")
    off = invoke("run", path, "--clock", "manual", "--ticks", "1", "--block-timeout", "0")
    assert off.exit_code == 0 and "interrupted" not in off.output
    tight = invoke("run", path, "--clock", "manual", "--ticks", "1", "--block-timeout", "1")
    assert tight.exit_code == 0 and "interrupted: onentry of state 's'" in tight.output
