"""The checker's cost grows with the program, not with its square: suggestions are computed
only for names that are missing, against a bounded candidate set, and large programs check
(the benchmark, bench/check_bench.py, measures the time; these tests pin the work done)."""

from __future__ import annotations

import difflib

import pytest

import lrp
from lrp.language import suggest
from lrp.language.check import check
from lrp.language.suggest import MAX_CANDIDATES, Names


def chain(states: int, misspelt: int = 0) -> str:
    lines = ["(machine chain"]
    lines += [f"  (state s{i})" for i in range(states)]
    lines += [f"  (ontime 10 s{i} -> s{i + 1})" for i in range(states - 1)]
    lines += [f"  (ontime 10 s{i} -> sx{i})" for i in range(misspelt)]
    return "\n".join(lines + [")", "(spawn chain s0)"]) + "\n"


@pytest.fixture
def difflib_calls(monkeypatch):
    """Every call of difflib.get_close_matches made by the suggestions: (word, candidates)."""
    calls: list[tuple[str, int]] = []
    real = difflib.get_close_matches

    def counted(word, possibilities, *args, **kwargs):
        possibilities = list(possibilities)
        calls.append((word, len(possibilities)))
        return real(word, possibilities, *args, **kwargs)

    monkeypatch.setattr(suggest.difflib, "get_close_matches", counted)
    return calls


def test_a_program_whose_names_all_resolve_asks_for_no_suggestion(difflib_calls):
    assert check(lrp.parse(chain(2_000))) == []
    assert difflib_calls == []


def test_suggestions_are_sought_once_per_missing_name_among_a_bounded_candidate_set(
    difflib_calls,
):
    diagnostics = check(lrp.parse(chain(5_000, misspelt=50)))
    assert len(diagnostics) == 50
    assert all(d.message.startswith("unknown state 'sx") for d in diagnostics)
    assert len(difflib_calls) == 50  # once per missing name, even if used twice
    assert {word for word, _ in difflib_calls} == {f"sx{i}" for i in range(50)}
    assert max(size for _, size in difflib_calls) <= MAX_CANDIDATES


def test_a_large_machine_still_suggests_a_name_one_edit_away():
    text = chain(3_000).replace("(spawn chain s0)", "(spawn chain s0) (spawn chain s12x3)")
    [diagnostic] = [d for d in check(lrp.parse(text)) if d.severity == "error"]
    assert diagnostic.message == "spawn of machine 'chain' in unknown state 's12x3'"
    assert diagnostic.hint == ("machine 'chain' has states: " + ", ".join(
        f"s{i}" for i in range(12)) + ", ... (2988 more) (did you mean 's123'?)")


def test_twenty_thousand_chained_states_check_clean():
    """Before the checker was linear this took over ten minutes."""
    assert check(lrp.parse(chain(20_000))) == []


def test_names_suggest_within_one_edit_among_many_and_like_difflib_among_few():
    many = Names(f"state{i}" for i in range(5_000))
    assert many.closest("state4999") == "state4999"
    assert many.closest("stat4999") == "state4999"
    assert many.closest("zzzzzzzz") is None
    few = ["tick", "tock", "waiting"]
    assert Names(few).closest("tok") == difflib.get_close_matches("tok", few, n=1)[0]
    assert Names(few).did_you_mean("tick") == ""
