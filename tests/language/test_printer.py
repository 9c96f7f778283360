"""Printing then re-parsing a program gives the same program."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.errors import Span
from lrp.language.printer import format_program
from lrp.language.syntax import Block

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.lrp"))
FOLLOWER = (Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp").read_text()


def shape(node: Any) -> Any:
    """Everything but positions, with blocks as the text Python sees."""
    if isinstance(node, Block):
        return ("Block", node.text)
    if isinstance(node, Span):
        return None
    if isinstance(node, tuple):
        return tuple(shape(item) for item in node)
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        fields = [f for f in dataclasses.fields(node) if f.compare]
        return (type(node).__name__, *(shape(getattr(node, f.name)) for f in fields))
    return node


def assert_round_trip(program: lrp.Program) -> None:
    text = format_program(program)
    again = lrp.parse(text)
    assert shape(again) == shape(program)
    assert format_program(again) == text


def test_examples_print_and_parse_back():
    for path in EXAMPLES:
        assert_round_trip(lrp.parse(path.read_text()))


def test_tricky_blocks_print_and_parse_back():
    text = """
(var a := [{"k": [1, 2]}["k"][0] + len("]")])
(var b := [1  # a ] in a comment
])
(machine m
  (state s (onentry [
      if a:
          b = 2
      else:
          b = 3]))
  (on [a > 1 and "]" != "["] *-> s)
  (on [
      a > 1
  ] s -> s go))
"""
    program = lrp.parse(text)
    assert_round_trip(program)
    assert '(on [a > 1 and "]" != "["] *-> s)' in format_program(program)


def test_the_layout_is_canonical():
    assert format_program(lrp.parse("(var x:=[1])(machine m(state s(running [x=x+1]))"
                                     "(ontime 5 s->s))(spawn m s)")) == (
        "(var x := [1])\n"
        "(machine m\n"
        "  (state s\n"
        "    (running [x=x+1]))\n"
        "  (ontime 5 s -> s))\n"
        "(spawn m s)\n"
    )


PIECES = st.sampled_from([
    "", "(state q)", "(var z := [1])", "(eps moving -> looking)", "(machine n (state a))",
    "\n  (state r (running [a = 1\n]))", "(spawn follower moving)", "(on [x > 1] a -> b)",
])


@settings(max_examples=200, deadline=None)
@given(st.integers(0, len(FOLLOWER)), st.integers(0, 6), PIECES)
def test_any_program_prints_and_parses_back(at, removed, piece):
    try:
        program = lrp.parse(FOLLOWER[:at] + piece + FOLLOWER[at + removed:])
    except lrp.LRPSyntaxError:
        return
    assert_round_trip(program)
