"""Interpreter benchmarks: steps per second, live-update latency, and step cost vs program size.

Run: `make bench` (or `python bench/interpreter_bench.py`). Prints numbers measured side by
side in one run; the machine is shared and noisy, so read ratios, not absolutes. Step costs
are this thread's CPU time (best round); latencies and the 1 kHz loop are wall time.
"""

from __future__ import annotations

import json
import os
import queue
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import lrp

sys.path.insert(0, str(Path(__file__).resolve().parent))  # plain_follower, beside this file

ROOT = Path(__file__).resolve().parent.parent
LINE_FOLLOWER = (ROOT / "examples" / "line_follower.lrp").read_text()


class ScriptedLight:
    """Light readings that cross the thresholds in a fixed pattern."""

    def __init__(self) -> None:
        self.pattern = [40] * 30 + [200] * 45
        self.index = 0

    def read(self) -> int:
        self.index += 1
        return self.pattern[self.index % len(self.pattern)]


class Motor:
    def forward(self, distance: float) -> None:
        pass

    def backward(self, distance: float) -> None:
        pass


class Bumper:
    def is_pressed(self) -> bool:
        return False


def robot() -> dict[str, object]:
    return {"light": ScriptedLight(), "bumper": Bumper(), "motors": Motor(),
            "leftmotor": Motor(), "rightmotor": Motor()}


def best_of(repeats: int, action) -> float:
    """The fastest of `repeats` timings of `action()`, in seconds of this thread's CPU time:
    on a shared machine, wall time also counts the time other processes took the core (on
    an idle one the two agree)."""
    times = []
    for _ in range(repeats):
        started = time.thread_time()
        action()
        times.append(time.thread_time() - started)
    return min(times)


def steps_per_second(source: str, steps: int = 20_000) -> float:
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, bindings=robot(), clock=clock)

    def run() -> None:
        for _ in range(steps):
            interpreter.step()
            clock.advance(10)

    return steps / best_of(3, run)


def side_by_side(rounds: int = 15, steps: int = 4_000) -> tuple[float, float, float]:
    """Steps/s of the interpreter on the line follower, through `step()` and through
    `tick()` (the step without its StepRecord, as `lrp run` takes it), and of the
    hand-written plain-Python follower (bench/plain_follower.py) on the same scripted robot,
    in alternating rounds (so a busy neighbour slows all three alike); the best round of
    each."""
    from plain_follower import PlainFollower

    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(LINE_FOLLOWER, bindings=robot(), clock=clock)
    tick_clock = lrp.ManualClock()
    ticked = lrp.Interpreter(LINE_FOLLOWER, bindings=robot(), clock=tick_clock)
    plain_clock = lrp.ManualClock()
    follower = PlainFollower(robot(), plain_clock.now, plain_clock.sleep)

    def interpreted() -> None:
        for _ in range(steps):
            interpreter.step()
            clock.advance(10)

    def ticking() -> None:
        for _ in range(steps):
            ticked.tick()
            tick_clock.advance(10)

    def plain() -> None:
        for _ in range(steps):
            follower.step()
            plain_clock.advance(10)

    best = [float("inf")] * 3
    for _ in range(rounds):
        best[0] = min(best[0], best_of(1, interpreted))
        best[1] = min(best[1], best_of(1, ticking))
        best[2] = min(best[2], best_of(1, plain))
    return steps / best[0], steps / best[1], steps / best[2]


BARE_RUN = """
import resource, sys
sys.path.insert(0, {bench!r})
import lrp
from interpreter_bench import LINE_FOLLOWER, robot
clock = lrp.ManualClock()
interpreter = lrp.Interpreter(LINE_FOLLOWER, bindings=robot(), clock=clock)
for _ in range({steps}):
    interpreter.step()
    clock.advance(10)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def bare_rss_mb(steps: int = 200_000) -> float:
    """Peak RSS (MB) of a fresh Python process running only the interpreter on the line
    follower for `steps` steps (33 simulated minutes at 10 ms a step)."""
    code = BARE_RUN.format(bench=str(Path(__file__).resolve().parent), steps=steps)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    return float(result.stdout.strip())


def generated_program(states: int, with_blocks: bool = True) -> str:
    """A machine with `states` states in a chain of timeouts, plus a follower-like part."""
    lines = ["(var limit := [100])", "(machine big"]
    for number in range(states):
        running = f" (running [count = count + {number % 7}])" if with_blocks else ""
        lines.append(f"  (state s{number}{running})")
        lines.append(f"  (ontime limit s{number} -> s{(number + 1) % states} t{number})")
    lines.append("  (var count := [0]))")
    lines.append("(spawn big s0)")
    return "\n".join(lines)


def update_latency_ms(source: str, edit: str, repeats: int = 20) -> float:
    """Median ms of `update()` alternating between two texts (parse + diff + apply)."""
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, bindings=robot(), clock=clock)
    timings = []
    texts = [edit, source]
    for number in range(repeats):
        started = time.perf_counter()
        result = interpreter.update(texts[number % 2])
        timings.append((time.perf_counter() - started) * 1000)
        assert result.applied and not result.restarted, result
    return statistics.median(timings)


def with_inactive_states(extra: int) -> str:
    """The line follower with `extra` inactive states added to its outer machine."""
    states = "\n".join(f"  (state extra{n} (running [motors.forward(step)]))" for n in range(extra))
    transitions = "\n".join(f"  (on outofline extra{n} -> moving)" for n in range(extra))
    return LINE_FOLLOWER.replace("  (state end))", f"  (state end)\n{states}\n{transitions})")


def steps_at_1khz(with_observer: bool, seconds: float = 2.0) -> tuple[float, int]:
    """Steps/s of run(delay_ms=1) on the real clock, optionally followed by a UI-like
    observer: a subscriber queueing every record, and a thread taking 60 snapshots a second."""
    interpreter = lrp.Interpreter(LINE_FOLLOWER, bindings=robot())
    records: queue.SimpleQueue[object] = queue.SimpleQueue()
    snapshots = 0
    done = threading.Event()

    def follow() -> None:
        nonlocal snapshots
        while not done.wait(1 / 60):
            json.dumps(interpreter.snapshot())
            snapshots += 1

    follower = threading.Thread(target=follow)
    if with_observer:
        interpreter.subscribe(records.put)
        follower.start()
    runner = threading.Thread(target=interpreter.run, kwargs={"delay_ms": 1})
    runner.start()
    time.sleep(seconds)
    interpreter.stop()
    done.set()
    runner.join()
    if with_observer:
        follower.join()
    return interpreter.step_count / seconds, snapshots


def main() -> None:
    print(f"lrp interpreter benchmark (load average {os.getloadavg()[0]:.1f} at the start)")
    rate, ticks, plain = side_by_side()
    print(f"  line follower, scripted robot: {rate:,.0f} steps/s "
          f"({1e6 / rate:.1f} us/step); through tick(), without the StepRecord: "
          f"{ticks:,.0f} steps/s ({1e6 / ticks:.1f} us/step)")
    print(f"  the same machine in plain Python (bench/plain_follower.py), in alternating "
          f"rounds: {plain:,.0f} steps/s ({1e6 / plain:.2f} us/step); the interpreter takes "
          f"{plain / rate:.1f}x as long (target <= 12x)")
    print(f"  bare interpreter on the line follower, 200,000 steps: peak RSS "
          f"{bare_rss_mb():.1f} MB (budget 40 MB)")

    edited = LINE_FOLLOWER.replace("(var turn := [100])", "(var turn := [100]) (var extra := [1])")
    follower_ms = update_latency_ms(LINE_FOLLOWER, edited)
    print(f"  update latency, line follower, a global added: {follower_ms:6.2f} ms  (budget 2 ms)")
    big = generated_program(2000)
    edits = {
        "a global added on line 1": big.replace(
            "(var limit := [100])", "(var limit := [100]) (var other := [1])"),
        "a block edited mid-machine": big.replace(
            "(state s1000 (running [count = count + 6]))",
            "(state s1000 (running [count = count + 7]))"),
        "a state inserted mid-machine (every later line moves)": big.replace(
            "  (state s1000 ", "  (state extra)\n  (state s1000 "),
    }
    for name, edited in edits.items():
        big_ms = update_latency_ms(big, edited, repeats=8)
        print(f"  update latency, 2,000 states, {name}: {big_ms:6.2f} ms  (budget 50 ms)")
    started = time.perf_counter()
    lrp.parse(generated_program(2000).replace("count + ", "count + 0 + "))
    cold_ms = (time.perf_counter() - started) * 1000
    print(f"  cold parse (every block compiled), 2,000 states: {cold_ms:.1f} ms")

    alone, _ = steps_at_1khz(with_observer=False)
    followed, snapshots = steps_at_1khz(with_observer=True)
    print(f"  run(delay_ms=1), real clock: {alone:,.0f} steps/s alone, {followed:,.0f} steps/s "
          f"followed by a UI ({snapshots} JSON snapshots, every record queued); "
          f"ratio {followed / alone:.2f}")

    small = steps_per_second(with_inactive_states(10))
    large = steps_per_second(with_inactive_states(1000))
    print(f"  per step, 10 inactive extra states:    {1e6 / small:6.1f} us")
    print(f"  per step, 1,000 inactive extra states: {1e6 / large:6.1f} us  "
          f"(ratio {small / large:.2f}; flat is 1.00)")
    print(f"  (load average {os.getloadavg()[0]:.1f} at the end)")


if __name__ == "__main__":
    main()
