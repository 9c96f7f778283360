"""A fast slice of the parser's mutation fuzzer (bench/fuzz_parser.py; `make fuzz` runs
1,000,000 cases): mutated examples give a Program or an LRPSyntaxError, nothing else, and
the incremental re-parse agrees with the full parse."""

from __future__ import annotations

import importlib.util
from pathlib import Path

FUZZER = Path(__file__).resolve().parents[2] / "bench" / "fuzz_parser.py"


def load_fuzzer():
    spec = importlib.util.spec_from_file_location("fuzz_parser", FUZZER)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_five_hundred_mutated_examples_parse_or_fail_with_a_syntax_error_only():
    fuzzer = load_fuzzer()
    assert fuzzer.fuzz(500, seed=20261215) == []


def test_the_fuzzer_catches_an_escaping_exception():
    fuzzer = load_fuzzer()
    original = fuzzer.CORPUS[0]
    assert fuzzer.run_case(original, original) is None
    assert fuzzer.run_case(original, "(machine m (state a) (ontime 1₅5 a -> a))") is None


def test_mutations_change_the_text():
    fuzzer = load_fuzzer()
    texts = [text for original, text in fuzzer.cases(50, seed=3) if text != original]
    assert len(texts) >= 45


def test_fuzz_case_60943_of_seed_0_which_hung_the_re_parse_is_read_at_once():
    # A run of blanks after "(" where a machine header was: the header pattern backtracked
    # exponentially (src/lrp/language/incremental.py, _MACHINE_HEADER).
    fuzzer = load_fuzzer()
    original = (FUZZER.parents[1] / "examples" / "inline_events.lrp").read_text()
    text = ("; Inline events: a transition can carry its condition as a block instead of an "
            "event name.\n(var x := [0])\n(                           ; mm; edit itmachine"
            "(var x := [ counter\n  (state counting (running [x = x + 1]))\n  (state done)\n"
            "  (on [x > 3] counting -> done t-done))\n(spawn counter counting)\n")
    assert fuzzer.run_case(original, text) is None
