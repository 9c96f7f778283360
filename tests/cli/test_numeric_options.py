"""Every numeric option of `lrp run` refuses non-finite and out-of-range values as a usage
error, one line and status 2, before anything runs (issue 6, part A)."""

from __future__ import annotations

import pytest

from .helpers import BLINK, invoke

HEADLESS = ["--clock", "manual", "--ticks", "1"]
SIMULATED = ["--sim", "line", "--ticks", "1"]


@pytest.mark.parametrize(("args", "fragment"), [
    (["--delay", "inf", *HEADLESS], "'--delay': expected a finite number, got 'inf'"),
    (["--delay", "nan", *HEADLESS], "'--delay': expected a finite number, got 'nan'"),
    (["--delay", "-inf"], "'--delay': expected a finite number, got '-inf'"),
    (["--delay", "nan"], "'--delay': expected a finite number"),
    (["--delay", "1e300"], "'--delay': 1e+300 is not in the range 0<=x<=86400000"),
    (["--delay", "-1"], "'--delay': -1.0 is not in the range"),
    (["--duration", "nan"], "'--duration': expected a finite number, got 'nan'"),
    (["--duration", "inf"], "'--duration': expected a finite number, got 'inf'"),
    (["--duration", "0"], "'--duration': 0.0 is not in the range 0<x<=1000000000"),
    (["--duration", "1e10"], "'--duration': 10000000000.0 is not in the range"),
    (["--ticks", "nan"], "'--ticks': 'nan' is not a valid integer"),
    (["--ticks", "-1"], "'--ticks': -1 is not in the range x>=0"),
    (["--speed", "nan", *SIMULATED], "'--speed': expected a number from 0.001 to 1e+06"),
    (["--speed", "inf", *SIMULATED], "'--speed': expected a number from 0.001 to 1e+06"),
    (["--speed", "1e-300", *SIMULATED], "'--speed': expected a number from 0.001"),
    (["--speed", "1e300", *SIMULATED], "'--speed': expected a number from 0.001"),
    (["--speed", "-2", *SIMULATED], "'--speed': expected a number"),
    (["--seed", "-1", *SIMULATED], "'--seed': -1 is not in the range x>=0"),
    (["--seed", "nan", *SIMULATED], "'--seed': 'nan' is not a valid integer"),
])
def test_bad_numbers_are_one_line_usage_errors(write, args, fragment):
    result = invoke("run", write(BLINK), *args)
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: Invalid value for ")
    assert fragment in lines[0]
    assert lines[0].endswith("(see 'main run --help')")


@pytest.mark.parametrize("args", [
    ["--delay", "86400000", "--clock", "manual", "--ticks", "2"],
    ["--delay", "0", "--clock", "manual", "--ticks", "2"],
    ["--duration", "1e9", "--clock", "manual", "--until", "blink/done"],
    ["--sim", "line", "--ticks", "2", "--speed", "max"],
    ["--sim", "line", "--ticks", "2", "--speed", "1e6", "--seed", str(10**30)],
])
def test_numbers_at_the_bounds_run(write, args):
    result = invoke("run", write(BLINK), *args, "-q")
    assert result.exit_code == 0, result.stderr
    assert "summary:" in result.stderr


def test_a_huge_tick_limit_is_fine(write):
    result = invoke("run", write(BLINK), "--clock", "manual", "--ticks", str(10**30),
                    "--until", "blink/done", "-q")
    assert result.exit_code == 0
    assert "summary: blink/done became active" in result.stderr
