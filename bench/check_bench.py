"""Speed of `lrp.parse` and `lrp check` as programs grow: both should grow linearly.

A chain program has N states and N-1 ``ontime`` transitions (s0 -> s1 -> ... -> sN-1); the
misspelt variant adds 400 transitions to states that do not exist (each needing a "did you
mean" suggestion). Each figure is the best of a few repeats, printed side by side so the
growth is visible: per-state cost should stay flat from 1,000 to 20,000 states.
Run: ``python bench/check_bench.py [--sizes 1000 10000 20000] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.language import parse  # noqa: E402
from lrp.language.check import check  # noqa: E402

MISSPELT = 400


def chain_program(states: int, misspelt: int = 0) -> str:
    """``states`` states in one machine, chained by ``ontime`` transitions, plus `misspelt`
    transitions whose targets are typos of existing states."""
    lines = ["(machine chain"]
    lines += [f"  (state s{i})" for i in range(states)]
    lines += [f"  (ontime 10 s{i} -> s{i + 1})" for i in range(states - 1)]
    lines += [f"  (ontime 10 s{i} -> sx{i})" for i in range(min(misspelt, states))]
    lines.append(")")
    lines.append("(spawn chain s0)")
    return "\n".join(lines) + "\n"


def best(action: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 20_000])
    parser.add_argument("--repeats", type=int, default=3)
    options = parser.parse_args()

    print(f"{'states':>8} {'parse s':>9} {'check s':>9} {'µs/state':>9}   "
          f"{'+' + str(MISSPELT) + ' typos':>11} {'check s':>9}   diagnostics")
    for size in options.sizes:
        text = chain_program(size)
        program = parse(text)
        parse_time = best(lambda: parse(text), options.repeats)  # noqa: B023
        check_time = best(lambda: check(program), options.repeats)  # noqa: B023
        typo_program = parse(chain_program(size, MISSPELT))
        typo_time = best(lambda: check(typo_program), options.repeats)  # noqa: B023
        found = len(check(typo_program))
        print(f"{size:>8,} {parse_time:>9.3f} {check_time:>9.3f} "
              f"{1e6 * check_time / size:>9.1f}   {'':>11} {typo_time:>9.3f}   {found}")


if __name__ == "__main__":
    main()
