"""The language server's documents: a keystroke inside a block takes the quick path, and
every path gives exactly what a full parse and check of the text give."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.editor.documents import Document
from lrp.language.check import check

ROOT = Path(__file__).resolve().parents[2]
BASE = """(var n := [0])
(machine m
  (event go [n > 1])
  (state a (running [n = n + 1]))
  (state b) (state lost)
  (on go a -> b) (on [n > 5] b -> zz) (eps b -> a))
(spawn m a)
"""


def expected(text: str) -> list[tuple[str, str, int, int, str]]:
    try:
        found = check(lrp.parse(text, "d.lrp"))
    except lrp.LRPSyntaxError as error:
        found = [error.diagnostic]
    return [(d.code, d.message, d.line, d.column, str(d.region)) for d in found]


def seen(found: list[lrp.Diagnostic]) -> list[tuple[str, str, int, int, str]]:
    return [(d.code, d.message, d.line, d.column, str(d.region)) for d in found]


def test_a_keystroke_inside_a_block_keeps_the_program_and_shifts_findings_on_its_line():
    document = Document("file:///d.lrp", "d.lrp")
    document.update(BASE)
    program = document.program
    edited = BASE.replace("[n > 5]", "[n > 55]")
    assert seen(document.update(edited)) == expected(edited)
    assert document.program is program  # the quick path: no re-parse yet
    assert document.index is not None and document.program is not program  # caught up
    broken = BASE.replace("[n > 5]", "[n > ]")
    [error] = document.update(broken)
    assert seen([error]) == expected(broken)


EDITS = st.tuples(st.integers(0, len(BASE)), st.integers(0, 3),
                  st.text(alphabet="n1+ ()[]'\"#>\n;-abz", max_size=3))


@settings(max_examples=300, deadline=None)
@given(st.lists(EDITS, min_size=1, max_size=6))
def test_any_sequence_of_edits_gives_what_a_full_parse_and_check_give(edits):
    document = Document("file:///d.lrp", "d.lrp")
    text = BASE
    document.update(text)
    for position, length, inserted in edits:
        position = min(position, len(text))
        text = text[:position] + inserted + text[position + length:]
        assert seen(document.update(text)) == expected(text)


def test_a_bracket_typed_inside_a_block_that_closes_it_early_is_not_the_quick_path():
    """`[];n = n + 1]`: the block ends at the new `]`, and the `;` comments out the rest of
    the line, so the text no longer parses; hypothesis found the quick path calling it fine."""
    document = Document("file:///d.lrp", "d.lrp")
    document.update(BASE)
    edited = BASE.replace("[n = n + 1]", "[];n = n + 1]")
    assert seen(document.update(edited)) == expected(edited)
    assert expected(edited)[0][0] == "syntax-error"
