"""How the ROS tests start their Python subprocesses: ``launch.py -m lrp ARGS`` or
``launch.py SCRIPT ARGS``, as ``python -m lrp ARGS`` or ``python SCRIPT ARGS`` would, with
faulthandler on SIGUSR1. A test whose subprocess does not end sends it SIGUSR1 before
SIGTERM, so the failure shows where each of the process's threads was while it hung."""

from __future__ import annotations

import faulthandler
import runpy
import signal
import sys

faulthandler.register(signal.SIGUSR1, all_threads=True)
if sys.argv[1] == "-m":
    sys.argv = [sys.argv[2], *sys.argv[3:]]
    runpy.run_module(sys.argv[0], run_name="__main__", alter_sys=True)
else:
    sys.argv = sys.argv[1:]
    runpy.run_path(sys.argv[0], run_name="__main__")
