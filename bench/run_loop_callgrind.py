"""Instructions per simulated 10 ms step of the line follower's ``--speed max`` run loop.

What ``lrp run examples/line_follower.lrp --sim line --speed max --until follower/end``
does from its first step to ``follower/end`` (bench/sim_bench.py's (b): interpreter,
simulator and run glue together), counted by valgrind's callgrind: one warm run, then
``--runs`` counted runs, of which only the runner's free loop (`Runner._run_free`) is
counted (it is called through ``functools.reduce`` and callgrind collects only inside that
C function). Instruction counts do not depend on the load, so two checkouts can be compared
on a busy machine, one after the other; the hash seed (``PYTHONHASHSEED``, 0 unless set)
moves them by 1,000-2,000 and repeated runs of the same code by up to a few thousand, so
compare pairs run side by side and read differences of that size as noise.

While the run loop runs, the interpreter and the runner build their published views on a
wall-clock cadence (every few milliseconds). Under valgrind a step takes a millisecond or
more instead of about 10 µs, so views would be built every few steps instead of every few
hundred; the views are therefore turned off while counting (``--views`` keeps them).

Run: ``python bench/run_loop_callgrind.py [--runs 1] [--views] [--src DIR]`` (needs
``valgrind``); ``--src`` counts another checkout's ``src`` (its bench/sim_bench.py is
used too, so both checkouts must have one).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import functools, sys
bench, runs, views = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
sys.path.insert(0, bench)
import sim_bench
import lrp.runtime.interpreter as interpreter_module
import lrp.runtime.runner as runner_module
from lrp.runtime.runner import Runner
if not views:
    runner_module.VIEW_LOOK_S = interpreter_module.VIEW_EVERY_S = 1e9
free_loop = Runner._run_free
counting = False
def counted(self, *args):
    if not counting:
        return free_loop(self, *args)
    return functools.reduce(lambda _, __: free_loop(self, *args), [0], None)
Runner._run_free = counted
sim_bench.command_loop()  # warm: the world's maps are memoised, the code paths loaded
counting = True
simulated = steps = 0
for _ in range(runs):
    _, seconds, taken = sim_bench.command_loop()
    simulated += round(seconds * 100)
    steps += taken
print("COUNTED", simulated, steps)
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="counted runs (default 1)")
    parser.add_argument("--views", action="store_true",
                        help="keep the views' wall-clock cadence (see above)")
    parser.add_argument("--src", type=Path, default=ROOT / "src",
                        help="the lrp sources to count (default: this checkout's)")
    options = parser.parse_args()
    if shutil.which("valgrind") is None:
        raise SystemExit("run_loop_callgrind: valgrind is not installed "
                         "(apt-get install valgrind)")
    src = options.src.resolve()
    bench = src.parent / "bench"
    if not (bench / "sim_bench.py").is_file():
        raise SystemExit(f"run_loop_callgrind: {bench / 'sim_bench.py'} not found")
    seed = os.environ.get("PYTHONHASHSEED", "0")
    env = dict(os.environ, PYTHONPATH=str(src), PYTHONHASHSEED=seed)
    with tempfile.TemporaryDirectory() as scratch:
        result = subprocess.run(
            ["valgrind", "--tool=callgrind", "--collect-atstart=no",
             "--toggle-collect=functools_reduce",
             f"--callgrind-out-file={Path(scratch) / 'callgrind.out'}",
             sys.executable, "-c", CHILD, str(bench), str(options.runs),
             "1" if options.views else "0"],
            env=env, capture_output=True, text=True, cwd=src.parent)
    collected = re.search(r"Collected : (\d+)", result.stderr)
    counted = re.search(r"COUNTED (\d+) (\d+)", result.stdout)
    if result.returncode != 0 or collected is None or counted is None:
        sys.stderr.write(result.stdout + result.stderr)
        raise SystemExit(f"run_loop_callgrind: the counted run failed "
                         f"(exit status {result.returncode})")
    total = int(collected.group(1))
    simulated, steps = int(counted.group(1)), int(counted.group(2))
    print(f"{src}: {total / simulated:,.0f} instructions per simulated 10 ms step in the run "
          f"loop ({total / steps:,.0f} per interpreter step; {steps} interpreter steps, "
          f"PYTHONHASHSEED={seed}, views {'on' if options.views else 'off'})")


if __name__ == "__main__":
    main()
