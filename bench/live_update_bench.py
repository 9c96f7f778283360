"""Live-update budgets: every kind of edit to a 2,000-state program, and to the line follower.

Run: `python bench/live_update_bench.py` (part of `make bench`). Each figure is the median of
20 updates (parse + plan + apply), wall time with the CPU time of the updating thread beside
it (a loaded machine inflates the first, hardly the second), each applied to a fresh
interpreter running the original program, so restarts and renames are measured as they
happen; one line applies 20 edits in a row to one interpreter, as typing does. Budgets,
printed beside each figure, are for the default policy `local`: 16 ms (one frame of the
editor) for 2,000 states, 0.5 ms for the line follower; `paper`'s figures are beside them.
The load average is printed too: the machine may be shared and noisy.

Before each timed update on a fresh interpreter the garbage of the earlier ones is
collected, untimed: a dropped interpreter is a reference cycle that keeps its program
version (thousands of nodes) alive until the cyclic collector finds it, so without this
the collector's passes over the dead interpreters of earlier repeats fell inside the
updates timed after them. An editor runs one interpreter, whose replaced program versions
reference counting frees at once; the collections the update itself causes are timed.
"""

from __future__ import annotations

import gc
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import lrp

ROOT = Path(__file__).resolve().parent.parent
LINE_FOLLOWER = (ROOT / "examples" / "line_follower.lrp").read_text()
REPEATS = 20


def big_program(states: int = 2000) -> str:
    """A ring of `states` timed states with running blocks; the instance sits in s0, whose
    onentry spawns a nested machine in j, which goes on to i at the first step."""
    lines = ["(var limit := [100])", "(machine big", "  (var count := [0])"]
    lines.append("  (state s0 (onentry [count = 0])"
                 " (machine inner (state i (running [count = count + 1])) (state j)"
                 " (eps j -> i)) (onentry (spawn inner j)))")
    for number in range(1, states):
        lines.append(f"  (state s{number} (running [count = count + {number % 7}]))")
    for number in range(states):
        lines.append(f"  (ontime limit s{number} -> s{(number + 1) % states} t{number})")
    lines.append(")")
    lines.append("(spawn big s0)")
    return "\n".join(lines) + "\n"


def edits_of_big(source: str) -> dict[str, str]:
    mid = "  (state s1000 (running [count = count + 6]))"
    return {
        "a global added on line 1": source.replace(
            "(var limit := [100])", "(var limit := [100]) (var other := [1])"),
        "a block edited mid-machine": source.replace(mid, mid.replace("+ 6", "+ 7")),
        "a state inserted mid-machine": source.replace(mid, "  (state extra)\n" + mid),
        "an inactive state renamed": source.replace("(state s1000 ", "(state s1000x "),
        "the active state renamed (transitions not yet)": source.replace(
            "(state s0 ", "(state s0x "),
        "the machine renamed on its header line": source.replace(
            "(machine big", "(machine bigger"),
        "the machine and its spawn renamed in one edit": source.replace(
            "(machine big", "(machine bigger").replace("(spawn big s0)", "(spawn bigger s0)"),
        "a variable added on the machine's header line": source.replace(
            "(machine big", "(machine big (var early := [1])"),
        "a transition added on the machine's closing line": source.replace(
            "t1999)\n)", "t1999)\n  (eps s1 -> s2))"),
        "a space added before the machine's name": source.replace(
            "(machine big", "(machine  big"),
        "the machine split in two mid-way (fallback re-read)": source.replace(
            mid, ")\n(machine second\n" + mid),
        "a variable renamed": source.replace("(var count := [0])", "(var total := [0])"),
        "the active state's onentry changed (re-enter)": source.replace(
            "(onentry [count = 0])", "(onentry [count = 1])"),
        "the nested machine's active state removed (restart)": source.replace(
            "(state i (running [count = count + 1])) ", ""),
    }


class Timings:
    """Wall and CPU (this thread's) milliseconds of some updates: on a loaded machine the
    wall time waits for a core, the CPU time does not."""

    def __init__(self) -> None:
        self.wall: list[float] = []
        self.cpu: list[float] = []

    def measure(self, update: Callable[[], lrp.UpdateResult]) -> lrp.UpdateResult:
        wall, cpu = time.perf_counter(), time.thread_time()
        result = update()
        self.cpu.append((time.thread_time() - cpu) * 1000)
        self.wall.append((time.perf_counter() - wall) * 1000)
        return result

    @property
    def median(self) -> float:
        return statistics.median(self.wall)

    def shown(self) -> str:
        return f"{self.median:6.2f} ({statistics.median(self.cpu):5.2f})"


def median_update_ms(source: str, edited: str, policy: str,
                     bindings: Callable[[], dict[str, object]] = dict) -> tuple[Timings, str]:
    """Timings of `update(edited)` on fresh interpreters running `source`."""
    program = lrp.parse(source, "bench.lrp")
    timings = Timings()
    summary = ""
    for _ in range(REPEATS):
        interpreter = lrp.Interpreter(program, bindings=bindings(), clock=lrp.ManualClock(),
                                      update_policy=policy)
        interpreter.step()
        gc.collect()  # the earlier repeats' interpreters (see the module docstring)
        result = timings.measure(lambda: interpreter.update(edited))  # noqa: B023
        assert result.applied, result.summary()
        summary = result.summary()
    return timings, summary


def follower_bindings() -> dict[str, object]:
    class Device:
        def read(self) -> int:
            return 40

        def is_pressed(self) -> bool:
            return False

        def forward(self, distance: float) -> None:
            pass

        def backward(self, distance: float) -> None:
            pass

    device = Device()
    return {name: device for name in ("light", "bumper", "motors", "leftmotor", "rightmotor")}


def letter_by_letter(source: str) -> tuple[int, bool, Timings]:
    """Type `s0` -> `s0abcdefghij` one letter at a time into the active state's name."""
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, clock=clock)
    clock.advance(50)
    interpreter.step()
    before = (interpreter.active_states(), interpreter.instance("big").entered_at,
              interpreter.variables("big"))
    restarts = 0
    name = "s0"
    gc.collect()
    timings = Timings()
    for letter in "abcdefghij":
        source = source.replace(f"(state {name} ", f"(state {name}{letter} ")
        name += letter
        result = timings.measure(lambda: interpreter.update(source))  # noqa: B023
        restarts += len(result.restarts)
    after = (interpreter.active_states(), interpreter.instance("big").entered_at,
             interpreter.variables("big"))
    expected = [s.replace("big/s0", f"big/{name}") for s in before[0]]
    kept = after[0] == expected and after[1:] == before[1:]
    return restarts, kept, timings


def consecutive(source: str, count: int = REPEATS) -> tuple[Timings, bool]:
    """`count` states inserted mid-machine one after another into one running interpreter,
    each edit made to the text of the last: what typing in an editor does."""
    interpreter = lrp.Interpreter(source, clock=lrp.ManualClock())
    interpreter.step()
    gc.collect()
    timings = Timings()
    mid = "  (state s1000 "
    continued = True
    for number in range(count):
        source = source.replace(mid, f"  (state added{number})\n{mid}")
        result = timings.measure(lambda: interpreter.update(source))  # noqa: B023
        continued = continued and result.applied and not result.restarted
    return timings, continued


def syntax_error(source: str) -> Timings:
    """A '(' typed into a transition's target mid-machine: the update is refused and says
    where, as when an editor sends each keystroke; the re-parse falls back to re-reading
    the text around the edit."""
    program = lrp.parse(source, "bench.lrp")
    broken = source.replace("-> s1001 t1000)", "-> s(1001 t1000)")
    timings = Timings()
    for _ in range(REPEATS):
        interpreter = lrp.Interpreter(program, clock=lrp.ManualClock())
        interpreter.step()
        gc.collect()
        result = timings.measure(lambda: interpreter.update(broken))  # noqa: B023
        assert not result.applied and result.error is not None
    return timings


def verdict(timings: Timings, budget: float) -> str:
    return f"{budget:g} ms  {'ok' if timings.median < budget else 'OVER'}"


def main() -> None:
    load = ", ".join(f"{figure:.2f}" for figure in os.getloadavg())
    print(f"lrp live-update benchmark: median of {REPEATS} updates, wall ms (CPU ms of the "
          f"updating thread); load average {load}")
    big = big_program()
    print(f"  2,000 states{'local':>49}{'paper':>16}   budget (local)")
    for name, edited in edits_of_big(big).items():
        local, summary = median_update_ms(big, edited, "local")
        paper, _ = median_update_ms(big, edited, "paper")
        print(f"    {name:<52} {local.shown()}  {paper.shown()}   {verdict(local, 16)}"
              f"   [{summary[16:70]}]")
    timings, continued = consecutive(big)
    print(f"    {'20 states inserted one by one into one run':<52} {timings.shown()}"
          f"{'':16}   {verdict(timings, 16)}   [{'continued' if continued else 'RESTARTED'}]")
    timings = syntax_error(big)
    print(f"    {'a syntax error typed mid-machine (refused)':<52} {timings.shown()}"
          f"{'':16}   {verdict(timings, 16)}")
    restarts, kept, timings = letter_by_letter(big)
    print(f"    {'the active state renamed letter by letter (10)':<52} {timings.shown()}"
          f"{'':16}   {verdict(timings, 16)}   [{restarts} restarts, state and timers "
          f"{'kept' if kept else 'LOST'}]")
    follower = {
        "a global added": LINE_FOLLOWER.replace(
            "(var turn := [100])", "(var turn := [100]) (var extra := [1])"),
        "the active state renamed": LINE_FOLLOWER.replace("(state moving", "(state forward"),
        "a running block edited": LINE_FOLLOWER.replace(
            "(running [motors.forward(step)])", "(running [motors.forward(step * 2)])"),
    }
    print(f"  line follower{'local':>48}{'paper':>16}   budget (local)")
    for name, edited in follower.items():
        local, _ = median_update_ms(LINE_FOLLOWER, edited, "local", follower_bindings)
        paper, _ = median_update_ms(LINE_FOLLOWER, edited, "paper", follower_bindings)
        print(f"    {name:<52} {local.shown()}  {paper.shown()}   {verdict(local, 0.5)}")


if __name__ == "__main__":
    main()
