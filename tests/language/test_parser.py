"""The parser: the grammar of issue section 2, positions, and the golden table of errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.syntax import Block, Spawn

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_line_follower_parses_into_nested_machines():
    program = lrp.parse((EXAMPLES / "line_follower.lrp").read_text(), "line_follower.lrp")
    assert [var.name for var in program.variables] == [
        "lightthresh", "maxlook", "step", "back", "turn"
    ]
    follower = program.machines[0]
    assert [state.name for state in follower.states] == ["moving", "looking", "bumpturn", "end"]
    lookalgo = follower.states[1].machines[0]
    assert lookalgo.path == "follower/looking/lookalgo"
    assert [t.kind for t in lookalgo.transitions] == ["ontime"] * 4
    assert lookalgo.transitions[0].trigger == "time"
    spawn = follower.states[1].onentry[0]
    assert isinstance(spawn, Spawn) and (spawn.machine, spawn.state) == ("lookalgo", "lookleft")
    wildcard = follower.transitions[2]
    assert (wildcard.kind, wildcard.source, wildcard.target, wildcard.name) == (
        "wildcard", None, "bumpturn", "t-bumpturn"
    )
    assert program.spawns[0].machine == "follower"


def test_arrow_without_spaces_lexes_as_three_tokens():
    program = lrp.parse("(machine m (state s) (state t) (eps s->t) (on [True] *->s go))")
    eps, wildcard = program.machines[0].transitions
    assert (eps.source, eps.target, eps.name) == ("s", "t", None)
    assert (wildcard.kind, wildcard.target, wildcard.name) == ("wildcard", "s", "go")


def test_names_may_contain_dashes_and_digits():
    text = "(machine m-1 (state t-looking2) (ontime 500 t-looking2 -> t-looking2 t-x))"
    program = lrp.parse(text)
    transition = program.machines[0].transitions[0]
    assert (transition.trigger, transition.source, transition.name) == (500, "t-looking2", "t-x")


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_all_line_endings_are_accepted_with_the_same_positions(newline):
    lines = ["(var a := [1])", "(machine m", "  (state s (running [", "    x = 1", "    y = 2])))"]
    text = newline.join(lines)
    program = lrp.parse(text)
    state = program.machines[0].states[0]
    assert state.span.line == 3
    assert state.running is not None and state.running.span.line == 3


def test_brackets_in_strings_lists_and_comments_do_not_end_a_block():
    text = '(var a := [ {"k": [1, 2]}["k"][0] + len("]") ]) (var b := [1  # a ] here\n ])'
    program = lrp.parse(text)
    assert program.variables[0].init.text == '{"k": [1, 2]}["k"][0] + len("]")'
    assert program.variables[1].init.text == "1  # a ] here"


def test_triple_quoted_and_escaped_strings_in_blocks():
    text = "(var a := ['''a ] b''' + \"\\\"]\" + r'\\']'])"
    assert lrp.parse(text).variables[0].init.text.startswith("'''a ] b'''")


def test_block_indentation_is_relative_to_the_text_after_the_bracket():
    aligned = "(machine m (state s (onentry [x = 1\n                              y = 2])))"
    next_line = "(machine m (state s (onentry [\n      x = 1\n      if x:\n          y = 2])))"
    for text in (aligned, next_line):
        block = lrp.parse(text).machines[0].states[0].onentry[0]
        assert isinstance(block, Block)
        assert block.code.body is not None


def test_tabs_are_expanded_as_python_does():
    text = "(machine m\n\t(state s (onentry [\n\t\tx = 1\n\t\ty = 2])))"
    block = lrp.parse(text).machines[0].states[0].onentry[0]
    assert isinstance(block, Block) and block.text == "x = 1\ny = 2"


def test_block_value_is_its_last_expression():
    program = lrp.parse("(var a := [x = 2; x * 21]) (var b := [x = 1]) (var c := [ ])")
    a, b, c = program.variables
    assert a.init.code.tail is not None and a.init.code.body is not None
    assert b.init.code.tail is None
    assert c.init.code.body is None and c.init.code.tail is None


def test_state_items_are_kept_in_order_and_onentry_repeats():
    text = "(machine m (state s (onentry [a = 1]) (onentry (spawn n x)) (onentry [b = 2])))"
    onentry = lrp.parse(text).machines[0].states[0].onentry
    assert [type(item).__name__ for item in onentry] == ["Block", "Spawn", "Block"]


def test_layout_and_comments_do_not_change_the_program_value():
    a = lrp.parse("(machine m (state s (running [x = 1])) (eps s -> s))")
    b = lrp.parse("; comment\n(machine   m\n  (state s\n    (running [x = 1])) ; c\n (eps s->s))")
    assert a == b


def test_python_errors_are_reported_at_their_place_in_the_file():
    text = "(machine m\n  (state s\n    (running [\n      x = 1\n      y = = 2])))"
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(text, "robot.lrp")
    assert (caught.value.line, caught.value.column) == (5, 11)
    assert str(caught.value).startswith("robot.lrp:5:11: error: Python SyntaxError in block")


GOLDEN = [
    ("(machine m (state a) (onexit [x]))", 1, 23,
     "'onexit' is not allowed in a machine; allowed here: state, var, event, on, eps, ontime"),
    ("(onexit [x])", 1, 2,
     "'onexit' is not allowed at top level; allowed here: var, machine, spawn, import, export"),
    ("(machine m (state a (event e [x])))", 1, 22,
     "'event' is not allowed in a state; allowed here: onentry, running, onexit, machine"),
    ("(foo)", 1, 2,
     "unknown clause 'foo' at top level; allowed here: var, machine, spawn, import, export"),
    ("(machine m (state a) (state a))", 1, 22,
     "duplicate state 'a' in machine 'm': first defined at 1:12, again at 1:22"),
    ("(var x := [1])\n(var x := [2])", 2, 1,
     "duplicate var 'x' at top level: first defined at 1:1, again at 2:1"),
    ("(machine m (event e [1]) (event e [2]))", 1, 26,
     "duplicate event 'e' in machine 'm': first defined at 1:12, again at 1:26"),
    ("(machine m) (machine m)", 1, 13,
     "duplicate machine 'm' at top level: first defined at 1:1, again at 1:13"),
    ("(machine m (state a (running [1]) (running [2])))", 1, 35,
     "duplicate 'running' block in state 'a': first defined at 1:21, again at 1:35"),
    ("(machine m (state a)", 1, 1,
     "unclosed '(' of this machine 'm': the file ends before its ')'"),
    ("(machine m (on e a b))", 1, 20, "expected '->' after source state 'a', got 'b'"),
    ("(machine m (on e *-> ))", 1, 22, "expected the target state after the arrow, got ')'"),
    ("(machine m (eps *-> a))", 1, 17,
     "expected the source state of the 'eps' transition, got '*->'"),
    ("(machine m (ontime [1] a -> b))", 1, 20,
     "expected a timeout in ms (an integer or a variable name) after 'ontime', got a block"),
    ("(machine m (state a (onentry (x))))", 1, 31,
     "unknown clause 'x' in an onentry; allowed here: spawn"),
    ("(spawn m)", 1, 9, "expected the start state of machine 'm' after its name, got ')'"),
    ("(var x [1])", 1, 8, "expected ':=' after 'var x', got a block"),
    ("(var x := 1)", 1, 11, "expected a block [..] with the initial value of 'x', got '1'"),
    ("]", 1, 1, "unexpected ']' outside a block"),
    ("(machine m @)", 1, 12, "unexpected character '@'"),
    ("(var x := [1 # ] \n)", 1, 11, "unterminated block: this '[' has no matching ']'"),
    ('(var x := ["a ])', 1, 12, "unterminated string literal in block"),
    ("(var x := [x = ])", 1, 16, "Python SyntaxError in block: invalid syntax"),
    ("(var x := [\n  f(\n  ])", 2, 4, "Python SyntaxError in block: '(' was never closed"),
]


@pytest.mark.parametrize(("text", "line", "column", "message"), GOLDEN)
def test_golden_syntax_errors(text, line, column, message):
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(text, "bad.lrp")
    error = caught.value
    assert (error.message, error.line, error.column) == (message, line, column)
    rendered = str(error).splitlines()
    assert rendered[0] == f"bad.lrp:{line}:{column}: error: {message}"
    assert rendered[2].strip().startswith("^")


def test_comment_hides_closing_bracket_says_so():
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse("(var x := [1 # ] \n)")
    assert "inside a '#' comment" in str(caught.value)


def test_excerpt_caret_sits_under_the_error():
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse("(machine m (state a) (onexit [x]))")
    _, line, caret = str(caught.value).splitlines()[:3]
    assert line.strip() == "(machine m (state a) (onexit [x]))"
    assert caret.index("^") == line.index("onexit")


ATOMS = st.sampled_from([
    "(", ")", "[", "]", "machine", "state", "var", "event", "on", "eps", "ontime", "spawn",
    "onentry", "running", "onexit", "->", "*->", ":=", "a", "b", "t-1", "42", "[x]", "[1 +]",
    '"', "'", "#", ";", "\n", "\r", " ", "\t", "[f(]", "[[1]]", "\\", "@", "(state s)",
])


@settings(max_examples=400, deadline=None)
@given(st.lists(ATOMS, max_size=40).map(" ".join) | st.text(max_size=80))
def test_parse_raises_nothing_but_syntax_errors(text):
    try:
        lrp.parse(text)
    except lrp.LRPSyntaxError as error:
        assert error.line >= 1 and error.column >= 1


def test_absurdly_deep_nesting_is_a_syntax_error_not_a_crash():
    deep = "(machine m (state s " * 60 + ")" * 120
    with pytest.raises(lrp.LRPSyntaxError, match="nested more than 50 deep"):
        lrp.parse(deep)
    lrp.parse("(machine m (state s " * 49 + ")" * 98)


def test_python_too_deep_to_compile_is_a_syntax_error():
    with pytest.raises(lrp.LRPSyntaxError, match="nested too deeply"):
        lrp.parse("(var x := [" + "+".join(["1"] * 200_000) + "])")


def test_machines_nest_at_most_fifty_deep_as_docs_language_md_says():
    def nested(depth: int) -> str:
        opening = "".join(f"(machine m{i} (state s{i} " for i in range(1, depth + 1))
        return opening + "))" * depth

    lrp.parse(nested(50))
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(nested(51))
    assert caught.value.message == "machines nested more than 50 deep: 'm51' is too deep"
    docs = (Path(__file__).resolve().parents[2] / "docs" / "language.md").read_text()
    assert "Machines nest at most **50 deep**" in docs and caught.value.message in docs.replace(
        "\n  ", " ")
