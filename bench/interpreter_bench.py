"""Interpreter benchmarks: steps per second, live-update latency, and step cost vs program size.

Run: `make bench` (or `python bench/interpreter_bench.py`). Prints numbers measured side by
side in one run; the machine is shared and noisy, so read ratios, not absolutes.
"""

from __future__ import annotations

import json
import queue
import statistics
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
    """The fastest of `repeats` timings of `action()`, in seconds."""
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        action()
        times.append(time.perf_counter() - started)
    return min(times)


def steps_per_second(source: str, steps: int = 20_000) -> float:
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, bindings=robot(), clock=clock)

    def run() -> None:
        for _ in range(steps):
            interpreter.step()
            clock.advance(10)

    return steps / best_of(3, run)


def plain_steps_per_second(steps: int = 20_000) -> float:
    """The hand-written plain-Python follower on the same scripted robot."""
    from plain_follower import PlainFollower

    clock = lrp.ManualClock()
    follower = PlainFollower(robot(), clock.now, clock.sleep)

    def run() -> None:
        for _ in range(steps):
            follower.step()
            clock.advance(10)

    return steps / best_of(3, run)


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
    print("lrp interpreter benchmark")
    rate = steps_per_second(LINE_FOLLOWER)
    plain = plain_steps_per_second()
    print(f"  line follower, scripted robot: {rate:,.0f} steps/s "
          f"({1e6 / rate:.1f} us/step)")
    print(f"  the same machine in plain Python (bench/plain_follower.py): {plain:,.0f} steps/s "
          f"({1e6 / plain:.2f} us/step); the interpreter takes {plain / rate:.0f}x as long "
          "(target <= 12x)")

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


if __name__ == "__main__":
    main()
