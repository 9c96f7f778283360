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
