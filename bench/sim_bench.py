"""Speed of the built-in simulator, in simulated seconds per wall-clock second.

(a) the bare simulator under a scripted edge-following controller that makes the same device
calls per 10 ms step as the paper's line follower (two light reads, two bumper reads, one motor
command); it drives into the far box and keeps pushing, so it also measures contact geometry;
(b) ``lrp run examples/line_follower.lrp --sim line --speed max --until follower/end``: the run
loop of the real command (its session, runner, log to a null stream, the simulator backend),
from the first step to ``follower/end``, the best of a few repeats; then its split between the
simulator (the same device calls and clock moves replayed on a fresh simulation, nothing
else), the interpreter (the interpreter and the simulation stepped alone, as `lrp run`
configures the interpreter, less the simulator's share) and the run glue (runner, the records'
observers, log, backend: what the command's loop costs beyond that). Each repeat times the
three loops one after the other and the split gives each part's median and range over the
repeats (a difference of two timings can come out below zero when the load moved between
them); (c) the whole command as a process, for reference (start-up, imports and building the
world included), the best of a few repeats. ``--cpu`` times with the thread's CPU time
instead of the wall clock: on a machine shared with other work it is the steadier figure (the
wall clock also counts the time other processes hold the cores).
Run: ``python bench/sim_bench.py [--cpu] [--repeats N] [--plot out.png]``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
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
COMMAND = ["run", str(PROGRAM), "--sim", "line", "--speed", "max", "--until", "follower/end"]

#: What (a), (b) and the split are timed with: the wall clock, or (``--cpu``) thread CPU time.
timer: Callable[[], float] = time.perf_counter


def scripted_run(sim_seconds: float = 120.0) -> float:
    """Wall seconds for `sim_seconds` of the scripted controller on the `line` world."""
    simulation = Simulation("line")
    devices = simulation.bindings()
    light, bumper = devices["light"], devices["bumper"]
    left, right = devices["leftmotor"], devices["rightmotor"]
    advance = simulation.clock.advance
    start = timer()
    for _ in range(int(sim_seconds * 1000 / DT_MS)):
        dark = light.read() + light.read() < 2 * 128
        if bumper.is_pressed() or bumper.is_pressed():
            right.backward(1)
        elif dark:
            left.forward(1)
        else:
            right.forward(1)
        advance(DT_MS)
    return timer() - start


# -- (b): the run loop of `lrp run ... --sim line --speed max` ------------------------------


Call = tuple[str, str, tuple[Any, ...]]


class _Logged:
    """A device or clock that logs every call made to it, then makes it."""

    def __init__(self, name: str, target: Any, log: list[Call]) -> None:
        self._name, self._target, self._log = name, target, log

    def __getattr__(self, method: str) -> Any:
        function = getattr(self._target, method)
        if not callable(function):
            return function

        def logged(*args: Any) -> Any:
            self._log.append((self._name, method, args))
            return function(*args)

        return logged


def _session(log: list[Call] | None = None) -> tuple[Any, Any, Any]:
    """A `lrp run` session for COMMAND's options (its simulator backend logging the device
    and clock calls into `log` when given), with what `Session.run` needs."""
    from lrp.cli import simulated
    from lrp.cli.run_command import RunOptions, Session, _parse_or_exit, make_backend

    options = RunOptions(file=str(PROGRAM), sim_world="line", speed=math.inf,
                         until="follower/end")
    text = PROGRAM.read_text("utf-8")
    program = _parse_or_exit(text, options.file)
    backend, step_ms, pacer = make_backend(options, None)
    if log is not None:
        assert isinstance(backend, simulated.SimBackend)
        backend = _LoggingBackend(backend, log)
    return Session(options, program, backend, None), (text, step_ms, pacer), backend


class _LoggingBackend:
    """The simulator backend, with the simulation's devices, clock and steps logged."""

    def __init__(self, backend: Any, log: list[Call]) -> None:
        self._backend, self._log = backend, log

    def __getattr__(self, name: str) -> Any:
        return getattr(self._backend, name)

    @property
    def clock(self) -> Any:
        return _Logged("clock", self._backend.clock, self._log)

    def bindings(self) -> dict[str, Any]:
        return {name: _Logged(name, device, self._log)
                for name, device in self._backend.bindings().items()}

    def after_step(self, dt_ms: float) -> None:
        self._log.append(("clock", "advance", (dt_ms,)))
        self._backend.after_step(dt_ms)


def command_loop(log: list[Call] | None = None) -> tuple[float, float, int]:
    """One run of COMMAND's loop, its log on a null stream: (wall s, simulated s, steps)."""
    session, (text, step_ms, pacer), backend = _session(log)
    saved = sys.stderr
    with open(os.devnull, "w", encoding="utf-8") as null:
        sys.stderr = null
        session.log.stream = null
        try:
            backend.setup()  # built before the clock starts, as `lrp run` does before step 1
            backend.setup = lambda: None
            start = timer()
            status = session.run(text, step_ms, pacer)
            wall = timer() - start
        finally:
            sys.stderr = saved
    if status != 0 or session.interpreter is None:
        raise SystemExit(f"the line follower run failed (status {status})")
    if session.interpreter.active_states() != ["follower/end"]:
        raise SystemExit(f"the run ended in {session.interpreter.active_states()}")
    steps = session.runner.steps if session.runner is not None else 0
    return wall, session.interpreter.time() / 1000.0, steps


def bare_loop() -> tuple[float, float]:
    """The interpreter and the simulation alone, stepped as the run loop steps them until
    ``follower/end`` (its only subscriber sees the transition to it): (wall s, simulated s).
    What the command's loop costs beyond this is the run glue (runner, records' observers,
    log, backend)."""
    import gc

    import lrp
    from lrp.cli.option_types import DEFAULT_BLOCK_TIMEOUT_MS
    from lrp.runtime.notices import wants

    simulation = Simulation("line", dt_ms=DT_MS)
    ended: list[bool] = []

    # Only transitions, as the command's tally hears them for --until: a subscriber that
    # hears every kind would have the interpreter make the entry and exit records the
    # command's loop never makes, and the glue would come out below zero.
    @wants("transition")
    def until(record: lrp.Record) -> None:
        if record.target == "end" and record.path == "follower":
            ended.append(True)

    interpreter = lrp.Interpreter(PROGRAM.read_text("utf-8"), bindings=simulation.bindings(),
                                  clock=simulation.clock, filename=str(PROGRAM),
                                  subscribers=[until], block_timeout_ms=DEFAULT_BLOCK_TIMEOUT_MS)
    step, advance = interpreter.tick, simulation.advance  # as the run loop steps it
    gc.freeze()  # as `lrp run` does once the program is loaded
    try:
        start = timer()
        # `while True` and a break, not `while not ended`: CPython 3.11 specialises a loop
        # in a function entered once only through its unconditional backward jump.
        while True:
            step()
            advance(DT_MS)
            if ended:
                break
        wall = timer() - start
    finally:
        gc.unfreeze()
    return wall, simulation.time_ms / 1000.0


def replay_simulator_calls(log: list[Call]) -> float:
    """Wall seconds for the simulator alone: the logged calls made again, in order, on a
    fresh simulation of the same world through the same device objects."""
    simulation = Simulation("line")
    devices: dict[str, Any] = dict(simulation.bindings(), clock=simulation.clock)
    calls: list[tuple[Callable[..., Any], tuple[Any, ...]]] = [
        (getattr(devices[name], method), args) for name, method, args in log]
    start = timer()
    for function, args in calls:
        function(*args)
    return timer() - start


def whole_command() -> float:
    """Wall seconds for COMMAND as a process, from start to exit."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "lrp", *COMMAND], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=dict(os.environ, PYTHONPATH=str(ROOT / "src")))
    return time.perf_counter() - start


def plot_run(plot: Path) -> None:
    """The paper's program until follower/end, its trajectory drawn to `plot`."""
    import lrp
    from lrp.sim.plot import plot_trajectory

    simulation = Simulation("line")
    interpreter = lrp.Interpreter(PROGRAM.read_text("utf-8"), bindings=simulation.bindings(),
                                  clock=simulation.clock)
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
    while simulation.time_ms < LIMIT_MS and "follower/end" not in interpreter.active_states():
        interpreter.step()
        simulation.advance(DT_MS)
    plot_trajectory(simulation.world, simulation.trajectory(), plot,
                    title="The paper's line follower on the 'line' world "
                          f"({simulation.time_ms / 1000:.1f} s simulated)", marks=marks)


def split_lines(rounds: list[tuple[float, float, float]], sim_steps: float,
                calls: int) -> list[str]:
    """(b)'s split, in µs per simulated step, from `rounds` of (the command's loop, the
    simulator's calls replayed alone, the bare interpreter and simulation), each round timed
    one after the other: for each part its median over the rounds and its range. The
    interpreter is the bare loop less the simulator, the run glue the command's loop less
    the bare loop, so a part's range can reach below zero when the load moved between the
    timings of a round; the medians need not add up to the total's exactly."""

    def us(seconds: float) -> float:
        return seconds / sim_steps * 1e6

    parts = [
        ("the command's loop (total)", [total for total, _, _ in rounds],
         "lrp run's loop: session, runner, log, simulator backend"),
        ("simulator", [sim for _, sim, _ in rounds],
         f"its {calls} device and clock calls replayed alone"),
        ("interpreter", [bare - sim for _, sim, bare in rounds],
         "the interpreter and simulation stepped alone, less the simulator"),
        ("run glue", [total - bare for total, _, bare in rounds],
         "the command's loop less the interpreter and simulation stepped alone"),
    ]
    lines = [f"    split, per simulated step: median (range) over {len(rounds)} rounds, "
             "each timing the three loops one after the other"]
    width = max(len(name) for name, _, _ in parts)
    for name, values, what in parts:
        values = sorted(us(value) for value in values)
        median = statistics.median(values)
        lines.append(f"      {name:<{width}}  {median:5.1f} µs ({values[0]:.1f} to "
                     f"{values[-1]:.1f}): {what}")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--plot", type=Path, help="write the line follower's trajectory PNG")
    parser.add_argument("--cpu", action="store_true",
                        help="time (a), (b) and the split with thread CPU time, not wall time")
    options = parser.parse_args()
    global timer
    if options.cpu:
        timer = time.thread_time
    per = "CPU-s" if options.cpu else "wall-s"
    load = os.getloadavg()[0]
    print(f"load average {load:.2f} on {os.cpu_count()} cores; (a), (b) and the split timed "
          f"with {'thread CPU time' if options.cpu else 'the wall clock'}")

    sim_seconds = 120.0
    wall = min(scripted_run(sim_seconds) for _ in range(options.repeats))
    steps = sim_seconds * 1000 / DT_MS
    print(f"(a) bare sim, scripted controller:      {sim_seconds / wall:6.0f} sim-s per {per} "
          f"({wall / steps * 1e6:.1f} µs per {DT_MS:g} ms step)")

    command_loop()  # warm: the world's maps are memoised, the code paths are loaded
    log: list[Call] = []
    command_loop(log)
    bare_loop()
    # Each repeat times the three loops one after the other, so that a split is made of
    # figures taken moments apart: on a shared machine, best-of figures taken minutes apart
    # can make a part larger than the whole.
    rounds: list[tuple[float, float, float]] = []  # (command's loop, simulator, bare loop)
    simulated = 0.0
    interpreter_steps = 0
    for _ in range(options.repeats):
        wall, simulated, interpreter_steps = command_loop()
        in_sim = replay_simulator_calls(log)
        bare, bare_simulated = bare_loop()
        if abs(bare_simulated - simulated) > 1e-6:
            raise SystemExit(f"the bare loop ended at {bare_simulated} s, the command at "
                             f"{simulated} s")
        rounds.append((wall, in_sim, bare))
    sim_steps = simulated * 1000 / DT_MS
    wall = min(total for total, _, _ in rounds)
    print(f"(b) line follower end to end (lrp run --sim line --speed max, the run loop): "
          f"{simulated / wall:6.0f} sim-s per {per}")
    print(f"    follower/end after {simulated:.1f} s simulated in {wall * 1000:.0f} ms {per[:-2]} "
          f"(best of {options.repeats}): {wall / sim_steps * 1e6:.1f} µs per simulated "
          f"{DT_MS:g} ms ({interpreter_steps} interpreter steps)")
    for line in split_lines(rounds, sim_steps, len(log)):
        print(line)
    process = min(whole_command() for _ in range(max(1, options.repeats // 2)))
    print(f"(c) the whole command as a process (start-up and world building included): "
          f"{process:.2f} s wall, {simulated / process:.0f} sim-s per wall-s")
    if options.plot is not None:
        plot_run(options.plot)
        print(f"    trajectory written to {options.plot}")


if __name__ == "__main__":
    main()
