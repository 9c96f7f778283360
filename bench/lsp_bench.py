"""Latency of ``lrp lsp`` diagnostics while typing in a large document.

Starts the language server as a subprocess, opens a 2,000-state document (one machine, a
chain of ``ontime`` transitions, a block per state) and sends single-keystroke edits, timing
each from the ``didChange`` sent to the ``publishDiagnostics`` of that version received. Edits are
sent as editors send them (the changed range only). They alternate between a keystroke inside
a block (still valid) and one that makes a syntax error and its undo; a keystroke outside any
block (a transition's target, the re-parse + check path) is measured separately. Beside
them: a full parse + check in-process, what a server re-reading everything would pay.
Run: ``python bench/lsp_bench.py [--states 2000] [--keystrokes 40]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT))

from tests.editor.lsp_client import LSPClient  # noqa: E402

from lrp.language import parse  # noqa: E402
from lrp.language.check import check  # noqa: E402


def document(states: int) -> str:
    lines = ["(var count := [0])", "(machine chain"]
    for number in range(states):
        lines.append(f"  (state s{number} (running [count = count + {number}]))")
    for number in range(states - 1):
        lines.append(f"  (ontime 10 s{number} -> s{number + 1})")
    lines.append(")")
    lines.append("(spawn chain s0)")
    return "\n".join(lines) + "\n"


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("--states", type=int, default=2000)
    options.add_argument("--keystrokes", type=int, default=40)
    args = options.parse_args()
    text = document(args.states)
    middle = text.index(f"count + {args.states // 2}]") + len("count + ")
    client = LSPClient()
    client.initialize(ROOT)
    uri = client.open(ROOT / "bench-document.lrp", text)
    client.diagnostics(uri, 1)
    valid: list[float] = []
    broken: list[float] = []
    line = text.count("\n", 0, middle)
    column = middle - (text.rfind("\n", 0, middle) + 1)
    stray = False
    for version in range(2, args.keystrokes + 2):
        if version % 4 == 0:  # a stray ')' inside a block: a Python syntax error
            change, edit, target, stray = ")", (line, column, line, column), broken, True
        elif stray:  # and its undo
            change, edit, target, stray = "", (line, column, line, column + 1), broken, False
        else:  # a digit: count + 1000 -> count + 11000, still valid
            change, edit, target = "1", (line, column, line, column), valid
        started = time.perf_counter()
        client.change(uri, version, change, edit)
        client.diagnostics(uri, version)
        target.append((time.perf_counter() - started) * 1000)
    names: list[float] = []
    where = text.index(f"-> s{args.states // 2})") + len("-> s")
    name_line = text.count("\n", 0, where)
    name_column = where - (text.rfind("\n", 0, where) + 1)
    for version in range(args.keystrokes + 2, args.keystrokes + 2 + args.keystrokes // 2):
        typed = version % 2 == 0  # type an 'x' into a transition's target, then delete it
        edit = (name_line, name_column, name_line, name_column + (0 if typed else 1))
        started = time.perf_counter()
        client.change(uri, version, "x" if typed else "", edit)
        client.diagnostics(uri, version)
        names.append((time.perf_counter() - started) * 1000)
    client.close()
    full = []
    for _ in range(5):
        started = time.perf_counter()
        check(parse(text, "bench.lrp"))
        full.append((time.perf_counter() - started) * 1000)
    every = valid + broken
    print(f"lrp lsp, {args.states}-state document ({len(text):,} characters), "
          f"{len(every) + len(names)} keystrokes")
    print(f"{'':36}{'median ms':>12}{'p90 ms':>10}{'max ms':>10}")
    for label, found in (("keystroke in a block -> diagnostics", every),
                         ("  still valid", valid),
                         ("  a syntax error / its undo", broken),
                         ("keystroke in a name (reparse+check)", names),
                         ("full parse + check, in-process", full)):
        ordered = sorted(found)
        p90 = ordered[min(len(ordered) - 1, int(len(ordered) * 0.9))]
        print(f"{label:36}{statistics.median(found):12.1f}{p90:10.1f}{max(found):10.1f}")
    print("budget: median keystroke -> diagnostics under 50 ms")


if __name__ == "__main__":
    main()
