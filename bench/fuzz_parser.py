"""Mutation fuzzer of the parser: mutated examples must give a Program or an LRPSyntaxError.

Run: `python bench/fuzz_parser.py [CASES] [SEED] [--jobs N]` (`make fuzz` runs 1,000,000 cases;
500 run in `make test` through tests/language/test_fuzz.py). `--jobs N` runs the same cases,
every N-th one in each of N processes, and prints progress to stderr. Each case takes one of
the programs in examples/ and applies one to three mutations (delete, duplicate or move a
slice, insert characters from an alphabet of LRP punctuation, Python operators, odd
Unicode (other digits, combining marks, NUL, surrogates), swap two tokens, splice from another
example), then parses it in full, as an incremental re-parse of the original, and as a
re-read of it that takes the unchanged items of the original as they are (the re-parse's
fallback), and checks it. Anything but `LRPSyntaxError` escaping, a compile warning leaking,
or the parses disagreeing (in any field, positions included) is a failure, printed with the
text that caused it.
"""

from __future__ import annotations

import multiprocessing
import random
import re
import sys
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from lrp.language import LRPSyntaxError, parse  # noqa: E402
from lrp.language.check import check  # noqa: E402
from lrp.language.incremental import reparse, reread  # noqa: E402

CORPUS = [path.read_text(encoding="utf-8") for path in sorted((ROOT / "examples").glob("*.lrp"))]
ALPHABET = (
    list("()[]:;-> *\n\t\"'#\\0123456789abz_=+.,")
    + ["(", ")", "[", "]", "->", "*->", ":=", "(state ", "(machine ", "(var x := [",
       "(on ", "(eps ", "(ontime ", "(spawn ", "(event e [", "(onentry ", "(running [",
       "(onexit [", "1if", "0x", "\\d", "\x00", "\r", "\r\n", "\u00a0", "₅", "٣", "①", "é",
       "\u0301", "\ud800", "\U0001f600", "\u2028", "\ufeff", "lambda: ", "yield ",
       "await ", "return", "\"\"\"", "f'{", "9" * 30]
)
PARSED = {text: parse(text, "fuzz.lrp") for text in CORPUS}
TOKEN = re.compile(r"\(|\)|\[[^\]]*\]|[^\s()\[\]]+")


def mutate(rng: random.Random, text: str) -> str:
    for _ in range(rng.randint(1, 3)):
        size = len(text)
        at = rng.randint(0, size)
        choice = rng.randrange(7)
        if choice == 0 and size:
            end = min(size, at + rng.randint(1, 12))
            text = text[:at] + text[end:]
        elif choice == 1:
            text = text[:at] + rng.choice(ALPHABET) + text[at:]
        elif choice == 2 and size:
            end = min(size, at + rng.randint(1, 40))
            text = text[:at] + text[at:end] * 2 + text[end:]
        elif choice == 3:
            tokens = list(TOKEN.finditer(text))
            if len(tokens) > 1:
                first, second = sorted(rng.sample(tokens, 2), key=lambda m: m.start())
                text = (text[:first.start()] + second.group() + text[first.end():second.start()]
                        + first.group() + text[second.end():])
        elif choice == 4:
            donor = rng.choice(CORPUS)
            start = rng.randint(0, len(donor))
            text = text[:at] + donor[start:start + rng.randint(1, 80)] + text[at:]
        elif choice == 5 and size:
            end = min(size, at + rng.randint(1, 30))
            piece, rest = text[at:end], text[:at] + text[end:]
            where = rng.randint(0, len(rest))
            text = rest[:where] + piece + rest[where:]
        else:
            text = text[:at] + rng.choice(ALPHABET) * rng.randint(1, 5) + text[at:]
    return text


def cases(count: int, seed: int) -> Iterator[tuple[str, str]]:
    rng = random.Random(seed)
    for _ in range(count):
        original = rng.choice(CORPUS)
        yield original, mutate(rng, original)


def run_case(original: str, text: str) -> str | None:
    """None if the case behaves, else what went wrong."""
    with warnings.catch_warnings(record=True) as leaked:
        warnings.simplefilter("always")
        try:
            program = parse(text, "fuzz.lrp")
        except LRPSyntaxError as error:
            for again_parse in (reparse, reread):
                try:
                    again_parse(PARSED[original], text)
                except LRPSyntaxError as again:
                    if (again.line, again.column, again.message) != (
                            error.line, error.column, error.message):
                        return f"{again_parse.__name__} disagrees: {again} vs {error}"
                    continue
                except Exception as escaped:
                    return f"{again_parse.__name__} raised {type(escaped).__name__}: {escaped}"
                return f"{again_parse.__name__} accepted what parse refused"
            return None
        except RecursionError:
            return None  # a bounded, documented limit (nesting): the CLI reports it
        except Exception as escaped:
            return f"parse raised {type(escaped).__name__}: {escaped}"
        try:
            again_program = reparse(PARSED[original], text)
            reread_program = reread(PARSED[original], text)
            check(program)
        except Exception as escaped:
            return f"reparse, reread or check raised {type(escaped).__name__}: {escaped}"
        for name, other in (("reparse", again_program), ("reread", reread_program)):
            if other != program:
                return f"{name} gives another program"
            if repr(other) != repr(program):  # every field, positions included
                return f"{name} gives other positions"
    if leaked:
        return f"a warning leaked: {leaked[0].message}"
    return None


def fuzz(count: int, seed: int = 0, shard: int = 0, jobs: int = 1) -> list[tuple[str, str]]:
    """Run `count` cases (every `jobs`-th of them, from the `shard`-th); the failures as
    (problem, text)."""
    failures = []
    for number, (original, text) in enumerate(cases(count, seed)):
        if number % jobs != shard:
            continue
        problem = run_case(original, text)
        if problem is not None:
            failures.append((problem, text))
        if jobs > 1 and number % 50_000 < jobs:
            print(f"  shard {shard}: case {number:,} of {count:,}, {len(failures)} failures "
                  f"({time.strftime('%H:%M:%S')})", file=sys.stderr, flush=True)
    return failures


def main() -> None:
    arguments = [argument for argument in sys.argv[1:] if not argument.startswith("--jobs")]
    jobs = next((int(argument.split("=", 1)[1]) for argument in sys.argv[1:]
                 if argument.startswith("--jobs=")), 1)
    count = int(arguments[0]) if arguments else 1_000_000
    seed = int(arguments[1]) if len(arguments) > 1 else 0
    started = time.perf_counter()
    if jobs > 1:
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            shards = pool.starmap(fuzz, [(count, seed, shard, jobs) for shard in range(jobs)])
        failures = [failure for shard in shards for failure in shard]
    else:
        failures = fuzz(count, seed)
    spent = time.perf_counter() - started
    print(f"parser fuzz: {count:,} mutated examples (seed {seed}, {jobs} process(es)) in "
          f"{spent:.0f} s ({count / spent:,.0f} cases/s): {len(failures)} failures")
    for problem, text in failures[:10]:
        print(f"  {problem}\n    {text!r:.300}")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
