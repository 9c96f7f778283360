"""Programs compared as sets of elements (U2)."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.diff import KINDS, Element, diff, diff_elements, elements

FOLLOWER = (Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp").read_text()


def changes(old: str, new: str) -> tuple[list[str], list[str], list[str]]:
    result = diff(lrp.parse(old), lrp.parse(new))
    return ([str(e) for e in result.added], [str(e) for e in result.removed],
            [str(e) for e in result.changed])


def test_U2_a_program_compared_with_itself_has_no_changes():
    assert diff(lrp.parse(FOLLOWER), lrp.parse(FOLLOWER)).empty


def test_U2_layout_and_comments_outside_blocks_are_not_changes():
    relaid = (
        FOLLOWER.replace("(machine follower\n", "(machine   follower ; the robot\n\n")
        .replace("\n  (state", "\n\t; a state\n\t(state")
        .replace(" -> ", "->")
    )
    assert relaid != FOLLOWER
    assert diff(lrp.parse(FOLLOWER), lrp.parse(relaid)).empty


def test_U2_elements_are_keyed_by_their_paths():
    added, removed, changed = changes(
        "(machine m (state a))",
        "(var g := [1]) (machine m (state a) (state b (machine n (state c) (var v := [2])))"
        " (event e [True]) (on e a -> b go)) (spawn m a)",
    )
    assert removed == [] and changed == []
    assert added == [
        "event m:e", "machine m/b/n", "spawn m", "state m/b", "state m/b/n/c",
        "transition m (on e a -> b go)", "var g", "var m/b/n:v",
    ]


def test_U2_changed_content_keeps_the_key():
    added, removed, changed = changes(
        "(var g := [1]) (machine m (state a (running [x = 1])) (event e [True]))",
        "(var g := [2]) (machine m (state a (running [x = 2])) (event e [False]))",
    )
    assert (added, removed) == ([], [])
    assert changed == ["event m:e", "state m/a", "var g"]


def test_U2_every_part_of_a_transition_is_its_key():
    added, removed, changed = changes(
        "(machine m (state a) (state b) (ontime 100 a -> b t))",
        "(machine m (state a) (state b) (ontime 200 a -> b t))",
    )
    assert added == ["transition m (ontime 200 a -> b t)"]
    assert removed == ["transition m (ontime 100 a -> b t)"]
    assert changed == []


def test_U2_a_changed_start_state_of_a_spawn_is_a_change():
    assert changes("(machine m (state a) (state b)) (spawn m a)",
                   "(machine m (state a) (state b)) (spawn m b)")[2] == ["spawn m"]


def test_U2_identical_transitions_count_separately():
    added, _, _ = changes("(machine m (state a) (eps a -> a))",
                          "(machine m (state a) (eps a -> a) (eps a -> a))")
    assert added == ["transition m (eps a -> a) #2"]


def test_U2_whitespace_inside_a_block_only_counts_where_python_sees_it():
    _, _, changed = changes("(var g := [ 1 + 1 ])", "(var g := [1 + 1])")
    assert changed == []
    _, _, changed = changes("(var g := [1 + 1])", "(var g := [1 + 2])")
    assert changed == ["var g"]


NAMES = st.sampled_from(["a", "b", "c"])


@st.composite
def programs(draw: st.DrawFn) -> str:
    states = draw(st.lists(NAMES, min_size=1, max_size=3, unique=True))
    body = " ".join(f"(state {s} (running [x = {draw(st.integers(0, 3))}]))" for s in states)
    transitions = " ".join(
        f"(ontime {draw(st.integers(0, 9))} {draw(NAMES)} -> {draw(NAMES)})"
        for _ in range(draw(st.integers(0, 3)))
    )
    return f"(var x := [{draw(st.integers(0, 2))}]) (machine m {body} {transitions})"


@settings(max_examples=150, deadline=None)
@given(programs(), programs())
def test_U2_diff_accounts_for_every_element(old, new):
    before, after = lrp.parse(old), lrp.parse(new)
    result = diff(before, after)
    if before == after:
        assert result.empty
    assert set(result.added).isdisjoint(result.removed)
    rebuilt = {key: content for key, content in elements(before).items()
               if key not in result.removed}
    rebuilt.update({key: elements(after)[key] for key in (*result.added, *result.changed)})
    assert rebuilt == elements(after)


def test_elements_sort_by_kind_then_key_however_they_are_listed():
    from lrp.language.diff import _order

    elements = [Element(kind, machine, name) for kind in ("var", "machine", "state", "event",
                                                          "transition", "spawn")
                for machine in ("", "m", "m/a/n") for name in ("x", "y #2")]
    assert [_order(e) for e in elements] == [e.sort_key() for e in elements]


def test_the_elements_of_one_kind_are_found_in_each_list_listed_by_scope_or_one_by_one():
    old = lrp.parse("(var g := [1])\n(machine m (var a := [1]) (state s) (state t) (eps s -> t))\n"
                "(spawn m s)\n")
    new = lrp.parse("(var h := [1])\n(machine m (var b := [1]) (state s) (state u) (eps s -> u))\n"
                "(machine k (state x))\n")
    changes = diff(old, new)
    bare = diff_elements(elements(old), elements(new))
    for listing in ("added", "removed", "changed"):
        for kind in KINDS:
            expected = tuple(e for e in getattr(changes, listing) if e.kind == kind)
            assert changes.of_kind(listing, kind) == expected == bare.of_kind(listing, kind)
    assert [str(e) for e in changes.of_kind("added", "var")] == ["var h", "var m:b"]
    assert changes.listed() == bare.listed()
    assert changes.listings == bare.listings
    for listing, elements_listed in zip(changes.listings, (bare.added, bare.removed,
                                                           bare.changed), strict=True):
        assert all(element in listing for element in elements_listed)
        assert len(listing) == len(elements_listed)
    assert Element("state", "m", "t") not in changes.listings[0]
