"""Speed of the built-in simulator, in simulated seconds per wall-clock second.

(a) the bare simulator under a scripted edge-following controller that makes the same device
calls per 10 ms step as the paper's line follower (two light reads, two bumper reads, one motor
command); (b) the paper's line follower program run by the real interpreter on the `line`
world, until ``follower/end`` is active. Run: ``python bench/sim_bench.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.sim import Simulation  # noqa: E402

DT_MS = 10.0


def bench_scripted(sim_seconds: float = 120.0) -> tuple[float, float]:
    """Run the scripted controller for `sim_seconds`; returns (speed-up, µs per step)."""
    sim = Simulation("line")
    devices = sim.bindings()
    light, bumper = devices["light"], devices["bumper"]
    left, right = devices["leftmotor"], devices["rightmotor"]
    advance = sim.clock.advance
    steps = int(sim_seconds * 1000 / DT_MS)
    start = time.perf_counter()
    for _ in range(steps):
        dark = light.read() < 128 and light.read() < 255
        if bumper.is_pressed() or bumper.is_pressed():
            right.backward(1)
        elif dark:
            left.forward(1)
        else:
            right.forward(1)
        advance(DT_MS)
    wall = time.perf_counter() - start
    return sim_seconds / wall, wall / steps * 1e6


def bench_line_follower(limit_s: float = 600.0) -> tuple[float, float, float] | None:
    """Run examples/line_follower.lrp via the interpreter; (speed-up, sim s to end, wall s)."""
    try:
        import lrp
        interpreter_class = lrp.Interpreter
    except (ImportError, AttributeError):
        return None
    source = (ROOT / "examples" / "line_follower.lrp").read_text("utf-8")
    sim = Simulation("line")
    interpreter = interpreter_class(source, bindings=sim.bindings(), clock=sim.clock)
    start = time.perf_counter()
    while sim.time_ms < limit_s * 1000 and "follower/end" not in interpreter.active_states():
        interpreter.step()
        sim.clock.advance(DT_MS)
    wall = time.perf_counter() - start
    simulated = sim.time_ms / 1000
    return simulated / wall, simulated, wall


def main() -> None:
    speed, per_step = bench_scripted()
    print(f"(a) bare sim, scripted controller: {speed:8.0f} sim-s per wall-s "
          f"({per_step:.1f} µs per {DT_MS:g} ms step)")
    result = bench_line_follower()
    if result is None:
        print("(b) line follower via the interpreter: skipped (lrp.Interpreter not available)")
        return
    speed, simulated, wall = result
    print(f"(b) line follower via the interpreter: {speed:8.0f} sim-s per wall-s "
          f"(follower/end after {simulated:.1f} s simulated, {wall:.2f} s wall)")


if __name__ == "__main__":
    main()
