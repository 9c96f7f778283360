"""Memory of the simulator's worlds: what building a simulation costs, by arena size.

Each world is measured in a fresh process (peak RSS growth over the bare interpreter, and
tracemalloc's peak of Python and numpy allocations), side by side: the shipped ``line``
world, empty arenas of 10 m and 100 m, and the budget case, a 100 m x 100 m arena with a 50 m
line (budget: under 100 MB). A few light readings are taken so that any lazy map is built.
Run: ``python bench/world_memory_bench.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

WORLDS = {
    "line (shipped)": "line",
    "10 m x 10 m, no lines": """
[arena]
size = [10000, 10000]
[robot]
start = { x = 500, y = 500 }
""",
    "100 m x 100 m, no lines": """
[arena]
size = [100000, 100000]
[robot]
start = { x = 500, y = 500 }
""",
    "100 m x 100 m, 50 m line": """
[arena]
size = [100000, 100000]
[[lines]]
points = [[1000, 1000], [36355, 36355]]
[robot]
start = { x = 1000, y = 1000 }
""",
    "100 m x 100 m, 50 m smooth zigzag": """
[arena]
size = [100000, 100000]
[[lines]]
points = [[1000, 1000], [11000, 11000], [1000, 21000], [11000, 31000], [1000, 41000]]
smooth = true
[robot]
start = { x = 1000, y = 1000 }
""",
}

MEASURE = r"""
import json, resource, sys, tracemalloc
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import numpy, shapely  # imported before measuring: they are not the world's cost
from lrp.sim import Simulation
from lrp.sim.worldfile import parse_world, load_world
spec = sys.argv[2]
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
tracemalloc.start()
world = load_world(spec) if "\n" not in spec else parse_world(spec, "bench.toml")
simulation = Simulation(world)
light = simulation.bindings()["light"]
readings = [light.read() for _ in range(10)]
peak = tracemalloc.get_traced_memory()[1]
tracemalloc.stop()
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"rss": (after - before) / 1024, "traced": peak / 2**20}))
"""


def measure(spec: str) -> dict[str, float]:
    done = subprocess.run([sys.executable, "-c", MEASURE, str(ROOT / "src"), spec],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1]}  # type: ignore[dict-item]
    result: dict[str, float] = json.loads(done.stdout)
    return result


def main() -> None:
    print(f"{'world':<36} {'peak RSS growth MB':>19} {'tracemalloc peak MB':>20}")
    for label, spec in WORLDS.items():
        result = measure(spec)
        if "error" in result:
            print(f"{label:<36} {'failed: ' + str(result['error'])}")
            continue
        print(f"{label:<36} {result['rss']:>19.1f} {result['traced']:>20.1f}")


if __name__ == "__main__":
    main()
