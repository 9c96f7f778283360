"""A parse that takes unchanged old items as they are gives exactly what a full parse gives."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.incremental import reread
from lrp.language.positions import same_node

from .test_incremental import BIG, FOLLOWER, assert_chain_equals_full_parses, everything, outcome

NESTED = """(var limit := [100])
(machine outer
  (var n := [0])
  (state a
    (onentry (spawn inner x))
    (machine inner
      (var m := [1])
      (state x (running [m = m + 1]))
      (state y)
      (event e [m > 3])
      (on e x -> y)))
  (state b)
  (ontime limit a -> b)
)
(spawn outer a)
"""

PIECES = st.sampled_from([
    "", "(", ")", "[", "]", "\n", " ", "x", "(state q)", "(var z := [1])", ";", "#", '"',
    ")\n(machine second\n", "(machine n (state a))", "\n  (state r (running [a = 1\n]))",
    "(spawn big s0)", "(state s3)", "(var limit := [1])", "(state a", "t-", "->", "[1]",
    "(eps s1 -> s2)",
])


@settings(max_examples=400, deadline=None)
@given(st.sampled_from([FOLLOWER, BIG, NESTED]), st.integers(0, 10_000), st.integers(0, 12),
       PIECES, st.integers(1, 2))
def test_rereading_with_old_items_equals_a_full_parse(source, at, removed, piece, times):
    at %= len(source) + 1
    old = lrp.parse(source, "p.lrp")
    new = source[:at] + piece * times + source[at + removed:]
    assert outcome(lambda: reread(old, new)) == outcome(lambda: lrp.parse(new, "p.lrp"))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 8), PIECES), min_size=2,
                max_size=5))
def test_a_chain_of_rereads_equals_full_parses(edits):
    """Each re-read starts from the last one's program, whose items may have been moved
    lazily and taken from an older program again."""
    assert_chain_equals_full_parses(reread, BIG, edits)


def test_a_machine_split_in_two_takes_every_state_as_it_was():
    old = lrp.parse(BIG, "big.lrp")
    mid = "  (state s15 "
    text = BIG.replace(mid, ")\n(machine second\n" + mid)
    new = reread(old, text)
    assert everything(new) == everything(lrp.parse(text, "big.lrp"))
    big, second = new.machines[0], new.machines[1]
    assert big.states[3] is old.machines[0].states[3]  # before the edit: the very node
    assert same_node(second.states[0], old.machines[0].states[15])  # after it: moved
    assert second.path == "second" and len(second.transitions) == 30


def test_items_that_land_where_they_do_not_belong_are_read_as_text():
    old = lrp.parse(BIG, "big.lrp")
    for text in (BIG.replace("  (state s15 (running [count = count + 15]))",
                             "  (state s15 (running [count = count + 15])"),
                 BIG.replace("(machine big", "(state big"),
                 BIG.replace("(machine other", "(state s1)\n(machine other"),
                 BIG.replace("  (state s15 ", "  (state s3)\n  (state s15 "),
                 NESTED.replace("    (machine inner", "    (machine inner2 (state x))\n"
                                "    (machine inner")):
        assert outcome(lambda: reread(old, text)) == outcome(  # noqa: B023
            lambda: lrp.parse(text, "big.lrp"))  # noqa: B023


def test_a_nested_machine_moved_under_another_path_is_read_again():
    old = lrp.parse(NESTED, "n.lrp")
    text = NESTED.replace("  (state b)", "  (state b (machine copy (state x))))")
    text = NESTED.replace("(machine outer\n", "(machine outer2\n")
    new = reread(old, text)
    assert everything(new) == everything(lrp.parse(text, "n.lrp"))
    assert new.machines[0].states[0].machines[0].path == "outer2/a/inner"


def test_items_after_an_edit_that_adds_no_line_are_taken_as_they_are():
    old = lrp.parse(BIG, "big.lrp")
    line = "  (state s14 (running [count = count + 14]))\n"
    text = BIG.replace(line, line[:-1] + ") (machine second\n")
    new = reread(old, text)
    assert everything(new) == everything(lrp.parse(text, "big.lrp"))
    assert new.machines[1].states[0] is old.machines[0].states[15]
