"""Incremental re-parsing gives exactly what a full parse gives, positions included."""

from __future__ import annotations

import dataclasses
import types
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.errors import Span
from lrp.language.incremental import reparse
from lrp.language.positions import same_node
from lrp.language.syntax import Code

FOLLOWER = (Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp").read_text()


def code_key(code: types.CodeType | None) -> Any:
    if code is None:
        return None
    nested = tuple(code_key(c) for c in code.co_consts if isinstance(c, types.CodeType))
    return (code.co_firstlineno, tuple(code.co_positions()), nested)


def everything(node: Any) -> Any:
    """Every field of a syntax tree, spans and compiled code positions included."""
    if isinstance(node, Span):
        return tuple(node)
    if isinstance(node, tuple):
        return tuple(everything(item) for item in node)
    if isinstance(node, Code):
        return (code_key(node.body), code_key(node.tail), node.column_offset, node.normalized)
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        fields = dataclasses.fields(node)
        return (type(node).__name__, *(everything(getattr(node, f.name)) for f in fields))
    return node


def outcome(action: Any) -> Any:
    try:
        return everything(action())
    except lrp.LRPSyntaxError as error:
        return ("error", str(error))


PIECES = st.sampled_from([
    "", "(", ")", "[", "]", "\n", " ", "x", "(state q)", "(var z := [1])", ";", "#", '"',
    "(eps moving -> looking)", "(machine n (state a))", "\n  (state r (running [a = 1\n]))",
    "(spawn follower moving)", "t-", "->", "[1]",
])


@settings(max_examples=500, deadline=None)
@given(st.integers(0, len(FOLLOWER)), st.integers(0, 12), PIECES, st.integers(1, 2))
def test_reparse_equals_a_full_parse_after_any_edit(at, removed, piece, times):
    old = lrp.parse(FOLLOWER)
    new = FOLLOWER[:at] + piece * times + FOLLOWER[at + removed:]
    assert outcome(lambda: reparse(old, new)) == outcome(lambda: lrp.parse(new))


def test_reparse_reuses_untouched_items():
    old = lrp.parse(FOLLOWER)
    new = reparse(old, FOLLOWER.replace("(var turn := [100])", "(var turn := [90])"))
    assert new.machines[0] is old.machines[0]
    assert new.variables[4].init.text == "90"


def test_reparse_moves_later_items_when_lines_are_inserted():
    old = lrp.parse(FOLLOWER)
    new = reparse(old, FOLLOWER.replace("  (state end))", "  (state end)\n\n  (state extra))"))
    assert everything(new) == everything(lrp.parse(new.source))
    assert new.machines[0].states[-1].name == "extra"


def test_retyping_a_machine_name_on_its_header_line_reuses_every_item():
    old = lrp.parse(FOLLOWER, "f.lrp")
    for name in ("fol", "follower2", "f"):
        text = FOLLOWER.replace("(machine follower", f"(machine {name}")
        new = reparse(old, text)
        assert everything(new) == everything(lrp.parse(text, "f.lrp"))
        assert new.machines[0].states[0] is old.machines[0].states[0]  # reused, not re-read
    for text in (FOLLOWER.replace("(machine follower", "(machine 12"),
                 FOLLOWER.replace("(machine follower", "(machine follower (var q := [1])")):
        try:
            expected: Any = everything(lrp.parse(text, "f.lrp"))
        except lrp.LRPSyntaxError as error:
            expected = str(error)
        try:
            got: Any = everything(reparse(old, text))
        except lrp.LRPSyntaxError as error:
            got = str(error)
        assert got == expected


@settings(max_examples=300, deadline=None)
@given(st.integers(0, len(FOLLOWER)), st.integers(0, len(FOLLOWER)), st.integers(0, 6),
       PIECES, PIECES)
def test_reparse_equals_a_full_parse_after_two_edits_far_apart(at, other, removed, piece,
                                                               second):
    first, last = sorted((at, other))
    old = lrp.parse(FOLLOWER)
    new = (FOLLOWER[:first] + piece + FOLLOWER[first + removed:last]
           + second + FOLLOWER[max(last, first + removed):])
    assert outcome(lambda: reparse(old, new)) == outcome(lambda: lrp.parse(new))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 8), PIECES), min_size=2,
                max_size=5))
def test_a_chain_of_reparses_equals_full_parses(edits):
    """Each re-parse starts from the last one's program, whose later items were moved
    lazily: moving them again must still give every position a full parse gives."""
    assert_chain_equals_full_parses(reparse, FOLLOWER, edits)


def assert_chain_equals_full_parses(read: Any, source: str,
                                    edits: list[tuple[int, int, str]]) -> None:
    """Apply `edits` (at, removed, piece) one after another, each read by `read(program,
    text)` from the last program: every result, or error, is what a full parse gives."""
    program = lrp.parse(source)
    text = source
    for at, removed, piece in edits:
        at %= len(text) + 1
        text = text[:at] + piece + text[at + removed:]
        try:
            program = read(program, text)
        except lrp.LRPSyntaxError as error:
            assert outcome(lambda: lrp.parse(text)) == ("error", str(error))  # noqa: B023
            text = program.source
            continue
        assert everything(program) == everything(lrp.parse(text))


BIG = "\n".join([
    "(var limit := [100])",
    "(machine big",
    "  (var count := [0])",
    *(f"  (state s{n} (running [count = count + {n}]))" for n in range(30)),
    *(f"  (ontime limit s{n} -> s{(n + 1) % 30} t{n})" for n in range(30)),
    ")",
    "(machine other (state a) (state b) (eps a -> b))",
    "(spawn big s0)",
]) + "\n"


def test_an_edit_on_a_machine_header_after_its_name_is_followed_inside_it():
    old = lrp.parse(BIG, "big.lrp")
    for text in (BIG.replace("(machine big", "(machine big (var early := [1])"),
                 BIG.replace("(machine big", "(machine big ; a comment"),
                 BIG.replace("(machine big", "(machine big (state x)\n  (state y)")):
        new = reparse(old, text)
        assert everything(new) == everything(lrp.parse(text, "big.lrp"))
        assert same_node(new.machines[1], old.machines[1])  # not re-read: maybe moved
        assert new.machines[0].states[-1].running is not None
    for text in (BIG.replace("(machine big", "(machine  big"),
                 BIG.replace("(machine big", "(machine\n  big"),
                 BIG.replace("(machine big", "( machine ; the robot\n big2"),
                 BIG.replace("(machine big", "(machine other"),
                 BIG.replace("(machine big", "(machine 12"),
                 BIG.replace("(machine big", "(machine big2 x"),
                 BIG.replace("(machine big", "(machine bigger (var q := [1])"),
                 BIG.replace("(machine big", "(machine big)")):
        assert outcome(lambda: reparse(old, text)) == outcome(  # noqa: B023
            lambda: lrp.parse(text, "big.lrp"))  # noqa: B023


def test_a_machine_and_its_spawn_renamed_in_one_edit_reuse_every_state():
    old = lrp.parse(BIG, "big.lrp")
    text = BIG.replace("(machine big", "(machine bigger").replace("(spawn big", "(spawn bigger")
    new = reparse(old, text)
    assert everything(new) == everything(lrp.parse(text, "big.lrp"))
    assert new.machines[0].states[5] is old.machines[0].states[5]


def test_an_edit_on_a_machine_closing_line_before_its_paren_is_followed_inside_it():
    old = lrp.parse(BIG, "big.lrp")
    closing = "  (ontime limit s29 -> s0 t29)\n)\n"
    for text in (BIG.replace(closing, closing[:-2] + "  (eps s1 -> s2)\n)\n"),
                 BIG.replace(closing, closing[:-2] + "  (state extra) )\n"),
                 BIG.replace(closing, closing[:-2] + "  (state extra))\n)\n"),
                 BIG.replace(closing, closing[:-2] + ";)\n"),  # the ')' commented out
                 BIG.replace(closing, closing[:-2] + "(state x (running [a = 1; b = 2])))\n"),
                 BIG.replace(closing, closing[:-2] + "'x)'\n"),
                 BIG.replace(closing, closing[:-2] + "[)\n")):
        assert outcome(lambda: reparse(old, text)) == outcome(  # noqa: B023
            lambda: lrp.parse(text, "big.lrp"))  # noqa: B023
    new = reparse(old, BIG.replace(closing, closing[:-2] + "  (eps s1 -> s2)\n)\n"))
    assert new.machines[0].states[3] is old.machines[0].states[3]  # not re-read


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 14), st.integers(0, 4), st.sampled_from(
    ["", " ", "\n", "x", "2", ";c\n", "(", ")", "-", "big", " (var q := [1])", "(state t)"]))
def test_reparse_equals_a_full_parse_after_any_edit_of_a_machine_header(at, removed, piece):
    header = BIG.index("(machine big")
    old = lrp.parse(BIG)
    new = BIG[:header + at] + piece + BIG[header + at + removed:]
    assert outcome(lambda: reparse(old, new)) == outcome(lambda: lrp.parse(new))


@pytest.mark.parametrize("layout", [" " * 40, "\n" * 40, ";" * 40, " ;\n" * 20])
def test_a_long_run_of_layout_where_a_machine_header_was_is_read_at_once(layout):
    # Found by the parser fuzz: the header pattern backtracked through every split of a run
    # of blanks (or semicolons), exponential in its length, and the re-parse hung.
    old = lrp.parse("(machine m (state a))\n(spawn m a)\n")
    for text in (f"({layout}m (state a))\n(spawn m a)\n",
                 f"(machine{layout}(state a))\n(spawn m a)\n"):
        try:
            expected: object = lrp.parse(text)
        except lrp.LRPSyntaxError as error:
            expected = (error.line, error.column, error.message)
        try:
            found: object = reparse(old, text)
        except lrp.LRPSyntaxError as error:
            found = (error.line, error.column, error.message)
        assert found == expected
