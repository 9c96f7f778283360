"""The program index: candidates in lexical order however they are asked for, and the tables
of machines an edit left alone reused by the next version's index."""

from __future__ import annotations

from lrp.language import parse
from lrp.language.incremental import reparse
from lrp.runtime.index import CandidateTable, ProgramIndex

PROGRAM = """\
(machine m
  (state a) (state b) (state c) (state d) (state e) (state f)
  (on x a -> b t1)
  (on y *-> c w1)
  (eps b -> a)
  (ontime 5 a -> c)
  (eps zz -> a)
  (on y *-> d w2)
  (eps c -> d)
)
(machine other (state p) (state q) (eps p -> q))
(spawn m a)
"""


def expected(index: ProgramIndex, path: str, name: str) -> list[str]:
    machine = index.machines[path]
    return [t.text() for t in machine.transitions
            if t.kind == "wildcard" or t.source == name]


def test_candidates_are_own_transitions_and_wildcards_in_lexical_order_in_any_asking_order():
    program = parse(PROGRAM)
    names = ["a", "b", "c", "d", "e", "f"]
    for order in (names, names[::-1], ["c", "c", "a", "f", "e", "b", "d", "a"]):
        index = ProgramIndex(program)  # the first states are scanned, then the table built
        for name in order:
            found = [t.text() for t in index.candidates.get(("m", name), ())]
            assert found == expected(index, "m", name), (order, name)
    index = ProgramIndex(program)
    assert index.candidates.get(("m", "zz"), ()) == ()  # not a state: nobody's candidates
    assert index.candidates.get(("nowhere", "a"), ()) == ()
    assert [t.target for t in index.candidates.get(("other", "p"), ())] == ["q"]
    assert index.candidates.get(("other", "q"), ()) == ()


def test_more_states_asked_than_scanned_build_the_whole_table_once():
    index = ProgramIndex(parse(PROGRAM))
    for name in "abcdef"[:CandidateTable.SCANS]:
        index.candidates.get(("m", name), ())
    assert index.candidates.table("m") is None
    index.candidates.get(("m", "f"), ())
    assert index.candidates.table("m") is not None


def test_an_edit_in_one_machine_reuses_the_tables_of_the_others():
    old = parse(PROGRAM)
    before = ProgramIndex(old)
    before.candidates.get(("other", "p"), ())
    for name in "abcdef":
        before.candidates.get(("m", name), ())
    new = reparse(old, PROGRAM.replace("(eps p -> q)", "(eps q -> p)"))
    after = ProgramIndex(new, before)
    assert new.machines[0] is old.machines[0]
    assert after.states["m"] is before.states["m"]
    assert after.candidates.table("m") is before.candidates.table("m")
    assert after.states["other"] is not before.states["other"]
    assert [t.target for t in after.candidates.get(("other", "q"), ())] == ["p"]
    assert after.candidates.get(("other", "p"), ()) == ()
