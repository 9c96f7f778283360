"""Start-up cost of ``lrp`` commands, in CPU seconds of the whole process (user + system).

Each command is run several times as ``python -m lrp ...`` and the median is printed beside
the bare interpreter's start-up (``python -c pass``) measured in the same run, so the figure
that matters, what lrp adds, reads as a difference. CPU time, not wall time: the machine may
be shared. Run: ``python bench/startup_bench.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PROGRAM = ROOT / "examples" / "line_follower.lrp"
COMMANDS: list[tuple[str, list[str]]] = [
    ("python -c pass", ["-c", "pass"]),
    ("lrp --version", ["-m", "lrp", "--version"]),
    ("lrp check line_follower.lrp", ["-m", "lrp", "check", str(PROGRAM)]),
    ("lrp run --help", ["-m", "lrp", "run", "--help"]),
    ("lrp --help", ["-m", "lrp", "--help"]),
]


def cpu_seconds(args: list[str]) -> float:
    """CPU seconds (user + system) of one run of the interpreter with `args`."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, *args], env=env, cwd=ROOT, capture_output=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9, help="runs per command (median)")
    options = parser.parse_args()
    times: dict[str, list[float]] = {name: [] for name, _ in COMMANDS}
    for _ in range(options.repeat):  # alternate the commands, so load hits them alike
        for name, args in COMMANDS:
            times[name].append(cpu_seconds(args))
    base = statistics.median(times[COMMANDS[0][0]])
    print(f"load average {os.getloadavg()[0]:.2f}; median CPU of {options.repeat} runs each")
    for name, _ in COMMANDS:
        median = statistics.median(times[name])
        extra = (median - base) * 1000
        print(f"  {name:<30} {median * 1000:7.0f} ms   (+{extra:5.0f} ms over python)")


if __name__ == "__main__":
    main()
