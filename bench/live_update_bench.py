"""Live-update budgets: every kind of edit to a 2,000-state program, and to the line follower.

Run: `python bench/live_update_bench.py` (part of `make bench`). Each figure is the median of
20 updates (parse + plan + apply), each applied to a fresh interpreter that runs the original
program, so restarts and renames are measured as they happen; one line applies 20 edits in a
row to one interpreter, as typing does. Budgets, printed beside each figure: 16 ms (one frame
of the editor) for 2,000 states, 0.5 ms for the line follower, for the default policy
`local`; `paper`'s figures are printed beside them. The load average is printed too: the
machine may be shared and noisy.
"""

from __future__ import annotations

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
        "a header edit the re-parse cannot follow": source.replace(
            "(machine big", "(machine big (var early := [1])"),
        "a variable renamed": source.replace("(var count := [0])", "(var total := [0])"),
        "the active state's onentry changed (re-enter)": source.replace(
            "(onentry [count = 0])", "(onentry [count = 1])"),
        "the nested machine's active state removed (restart)": source.replace(
            "(state i (running [count = count + 1])) ", ""),
    }


def median_update_ms(source: str, edited: str, policy: str,
                     bindings: Callable[[], dict[str, object]] = dict) -> tuple[float, str]:
    """Median ms of `update(edited)` on fresh interpreters running `source`."""
    program = lrp.parse(source, "bench.lrp")
    timings = []
    summary = ""
    for _ in range(REPEATS):
        interpreter = lrp.Interpreter(program, bindings=bindings(), clock=lrp.ManualClock(),
                                      update_policy=policy)
        interpreter.step()
        started = time.perf_counter()
        result = interpreter.update(edited)
        timings.append((time.perf_counter() - started) * 1000)
        assert result.applied, result.summary()
        summary = result.summary()
    return statistics.median(timings), summary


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


def letter_by_letter(source: str) -> tuple[int, bool, float]:
    """Type `s0` -> `s0abcdefghij` one letter at a time into the active state's name."""
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, clock=clock)
    clock.advance(50)
    interpreter.step()
    before = (interpreter.active_states(), interpreter.instance("big").entered_at,
              interpreter.variables("big"))
    restarts = 0
    name = "s0"
    timings = []
    for letter in "abcdefghij":
        source = source.replace(f"(state {name} ", f"(state {name}{letter} ")
        name += letter
        started = time.perf_counter()
        result = interpreter.update(source)
        timings.append((time.perf_counter() - started) * 1000)
        restarts += len(result.restarts)
    after = (interpreter.active_states(), interpreter.instance("big").entered_at,
             interpreter.variables("big"))
    expected = [s.replace("big/s0", f"big/{name}") for s in before[0]]
    kept = after[0] == expected and after[1:] == before[1:]
    return restarts, kept, statistics.median(timings)


def consecutive(source: str, count: int = REPEATS) -> tuple[float, bool]:
    """Median ms of `count` states inserted mid-machine one after another into one running
    interpreter, each edit made to the text of the last: what typing in an editor does."""
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(source, clock=clock)
    interpreter.step()
    timings = []
    mid = "  (state s1000 "
    continued = True
    for number in range(count):
        source = source.replace(mid, f"  (state added{number})\n{mid}")
        started = time.perf_counter()
        result = interpreter.update(source)
        timings.append((time.perf_counter() - started) * 1000)
        continued = continued and result.applied and not result.restarted
    return statistics.median(timings), continued


def verdict(ms: float, budget: float) -> str:
    return f"{budget:g} ms  {'ok' if ms < budget else 'OVER'}"


def main() -> None:
    load = ", ".join(f"{figure:.2f}" for figure in os.getloadavg())
    print(f"lrp live-update benchmark (median of {REPEATS} updates, ms; load average {load})")
    big = big_program()
    print(f"  2,000 states{'local':>47}    paper   budget (local)")
    for name, edited in edits_of_big(big).items():
        local, summary = median_update_ms(big, edited, "local")
        paper, _ = median_update_ms(big, edited, "paper")
        print(f"    {name:<52} {local:6.2f}   {paper:6.2f}   {verdict(local, 16)}"
              f"   [{summary[16:70]}]")
    ms, continued = consecutive(big)
    print(f"    {'20 states inserted one after another (each edit':<52} {ms:6.2f}"
          f"            {verdict(ms, 16)}   [{'continued' if continued else 'RESTARTED'}]")
    print(f"    {'  of the last program, as typing does)':<52}")
    restarts, kept, ms = letter_by_letter(big)
    print(f"    {'the active state renamed letter by letter (10)':<52} {ms:6.2f}"
          f"            {verdict(ms, 16)}   [{restarts} restarts, state and timers "
          f"{'kept' if kept else 'LOST'}]")
    follower = {
        "a global added": LINE_FOLLOWER.replace(
            "(var turn := [100])", "(var turn := [100]) (var extra := [1])"),
        "the active state renamed": LINE_FOLLOWER.replace("(state moving", "(state forward"),
        "a running block edited": LINE_FOLLOWER.replace(
            "(running [motors.forward(step)])", "(running [motors.forward(step * 2)])"),
    }
    print(f"  line follower{'local':>46}    paper   budget (local)")
    for name, edited in follower.items():
        local, _ = median_update_ms(LINE_FOLLOWER, edited, "local", follower_bindings)
        paper, _ = median_update_ms(LINE_FOLLOWER, edited, "paper", follower_bindings)
        print(f"    {name:<52} {local:6.2f}   {paper:6.2f}   {verdict(local, 0.5)}")


if __name__ == "__main__":
    main()
