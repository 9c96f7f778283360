"""Speed of the built-in simulator, in simulated seconds per wall-clock second.

(a) the bare simulator under a scripted edge-following controller that makes the same device
calls per 10 ms step as the paper's line follower (two light reads, two bumper reads, one motor
command); (b) the paper's line follower program run by the real interpreter on the `line`
world until ``follower/end`` is active, and how much of that wall time the simulator took.
Each figure is the best of a few repeats. Run: ``python bench/sim_bench.py [--plot out.png]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.sim import Simulation  # noqa: E402

DT_MS = 10.0
LIMIT_MS = 600_000.0
PROGRAM = ROOT / "examples" / "line_follower.lrp"


def scripted_run(sim_seconds: float = 120.0) -> float:
    """Wall seconds for `sim_seconds` of the scripted controller on the `line` world."""
    simulation = Simulation("line")
    devices = simulation.bindings()
    light, bumper = devices["light"], devices["bumper"]
    left, right = devices["leftmotor"], devices["rightmotor"]
    advance = simulation.clock.advance
    start = time.perf_counter()
    for _ in range(int(sim_seconds * 1000 / DT_MS)):
        dark = light.read() + light.read() < 2 * 128
        if bumper.is_pressed() or bumper.is_pressed():
            right.backward(1)
        elif dark:
            left.forward(1)
        else:
            right.forward(1)
        advance(DT_MS)
    return time.perf_counter() - start


class _Stopwatch:
    """Accumulates the wall time spent inside wrapped callables."""

    def __init__(self) -> None:
        self.seconds = 0.0

    def wrap(self, function: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any) -> Any:
            start = time.perf_counter()
            try:
                return function(*args)
            finally:
                self.seconds += time.perf_counter() - start

        return timed


class _TimedDevice:
    """A device whose public methods are timed by a stopwatch."""

    def __init__(self, device: Any, stopwatch: _Stopwatch):
        for name in ("forward", "backward", "read", "is_pressed"):
            if hasattr(device, name):
                setattr(self, name, stopwatch.wrap(getattr(device, name)))


class _TimedClock:
    """The simulation's clock, timed by a stopwatch."""

    def __init__(self, simulation: Simulation, stopwatch: _Stopwatch):
        self.now = stopwatch.wrap(simulation.clock.now)
        self.sleep = stopwatch.wrap(simulation.advance)


def line_follower_run(
    *, measure_sim: bool = False, plot: Path | None = None
) -> tuple[float, float, float]:
    """Run the paper's program until follower/end; (wall s, simulated s, wall s inside the sim)."""
    import lrp

    simulation = Simulation("line")
    bindings: dict[str, Any] = simulation.bindings()
    clock: Any = simulation.clock
    stopwatch = _Stopwatch()
    if measure_sim:
        bindings = {name: _TimedDevice(device, stopwatch) for name, device in bindings.items()}
        clock = _TimedClock(simulation, stopwatch)
    interpreter = lrp.Interpreter(PROGRAM.read_text("utf-8"), bindings=bindings, clock=clock)

    marks: list[tuple[float, float, str]] = []

    def label(record: object) -> None:
        if isinstance(record, lrp.Record) and record.kind == "transition":
            if record.path == "follower":
                simulation.set_label(record.target)
                if record.name in ("t-bumpturn", "t-end"):
                    x, y, _ = simulation.pose
                    marks.append((x, y, f"{record.name} at {record.time / 1000:.1f} s"))

    interpreter.subscribe(label)
    simulation.set_label("looking")
    advance = stopwatch.wrap(simulation.advance) if measure_sim else simulation.advance
    start = time.perf_counter()
    while simulation.time_ms < LIMIT_MS and "follower/end" not in interpreter.active_states():
        interpreter.step()
        advance(DT_MS)
    wall = time.perf_counter() - start
    if plot is not None:
        from lrp.sim.plot import plot_trajectory

        plot_trajectory(simulation.world, simulation.trajectory(), plot,
                        title="The paper's line follower on the 'line' world "
                              f"({simulation.time_ms / 1000:.1f} s simulated)", marks=marks)
    return wall, simulation.time_ms / 1000, stopwatch.seconds


def _interpreter_available() -> bool:
    try:
        import lrp

        return hasattr(lrp, "Interpreter")
    except ImportError:
        return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--plot", type=Path, help="write the line follower's trajectory PNG")
    options = parser.parse_args()

    sim_seconds = 120.0
    wall = min(scripted_run(sim_seconds) for _ in range(options.repeats))
    steps = sim_seconds * 1000 / DT_MS
    print(f"(a) bare sim, scripted controller:     {sim_seconds / wall:6.0f} sim-s per wall-s "
          f"({wall / steps * 1e6:.1f} µs per {DT_MS:g} ms step)")

    if not _interpreter_available():
        print("(b) line follower via the interpreter: skipped (lrp.Interpreter not available)")
        return
    runs = [line_follower_run() for _ in range(options.repeats)]
    wall, simulated, _ = min(runs)
    steps = simulated * 1000 / DT_MS
    print(f"(b) line follower via the interpreter: {simulated / wall:6.0f} sim-s per wall-s "
          f"(follower/end after {simulated:.1f} s simulated, {wall:.2f} s wall, "
          f"{wall / steps * 1e6:.1f} µs per step)")
    timed_wall, _, in_sim = min(line_follower_run(measure_sim=True) for _ in range(3))
    print(f"    of which in the simulator (timed run): {in_sim / steps * 1e6:.1f} µs per step "
          f"({100 * in_sim / timed_wall:.0f}% of the timed run's wall time)")
    if options.plot is not None:
        line_follower_run(plot=options.plot)
        print(f"    trajectory written to {options.plot}")


if __name__ == "__main__":
    main()
