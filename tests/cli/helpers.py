"""Helpers for the command-line tests: in-process and real-process runs of ``lrp``."""

from __future__ import annotations

import os
import subprocess
import sys

from click.testing import CliRunner, Result

from lrp.cli import main

BLINK = """\
(var period := [30])
(machine blink
  (state on)
  (state off)
  (ontime period on -> off t-off)
  (ontime period off -> on t-on)
  (on [lrp.now() >= 100] *-> done t-done)
  (state done))
(spawn blink on)
"""

#: Environment for real processes: never wait for input, never open anything.
CI_ENV = {**os.environ, "CI": "true", "PYTHONUNBUFFERED": "1"}


def invoke(*args: object) -> Result:
    """Run the CLI in-process; stdin is empty and CI=true."""
    return CliRunner().invoke(main, [str(a) for a in args], env={"CI": "true"},
                              catch_exceptions=False)


def lrp_process(*args: object, timeout: float = 30.0) -> subprocess.CompletedProcess[str]:
    """Run ``python -m lrp ARGS`` as a real process."""
    return subprocess.run(
        [sys.executable, "-m", "lrp", *map(str, args)], capture_output=True, text=True,
        timeout=timeout, env=CI_ENV, stdin=subprocess.DEVNULL,
    )
