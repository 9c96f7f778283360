"""The Pygments lexer: found through the entry point, LRP outside blocks, Python inside."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pygments.lexers import get_lexer_by_name, get_lexer_for_filename
from pygments.token import Comment, Error, Keyword, Name, Operator, String

from lrp.editor.highlight import LRPLexer, block_end

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").rglob("*.lrp"))


def tokens(text: str) -> list[tuple[object, str]]:
    return [(token, value) for _, token, value in LRPLexer().get_tokens_unprocessed(text)]


def test_the_entry_point_registers_the_lexer_by_name_and_filename():
    assert isinstance(get_lexer_by_name("lrp"), LRPLexer)
    assert isinstance(get_lexer_for_filename("robot.lrp"), LRPLexer)


def test_pygmentize_dash_l_lrp_highlights_a_file(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "pygments", "-l", "lrp", "-f", "html",
         str(ROOT / "examples" / "line_follower.lrp")],
        capture_output=True, text=True, check=True,
    )
    assert '<span class="k">machine</span>' in done.stdout
    assert '<span class="c1">; The line follower' in done.stdout


def test_clauses_are_keywords_names_are_names_and_blocks_are_python():
    found = tokens("(machine m (state a (running [print('x]') and not done])) (on go a -> b))")
    assert (Keyword, "machine") in found and (Keyword, "state") in found
    assert (Keyword, "on") in found and (Operator, "->") in found
    assert (Name.Variable, "m") in found and (Name.Variable, "go") in found
    assert (Name.Builtin, "print") in found
    assert (Keyword, "running") in found
    assert any(token in String and "x]" in value for token, value in found)
    assert (Operator.Word, "and") in found and (Operator.Word, "not") in found


def test_a_name_that_is_a_clause_word_is_a_keyword_only_right_after_a_paren():
    found = tokens("(machine state (state on))")
    assert found[1] == (Keyword, "machine") and found[3] == (Name.Variable, "state")
    assert (Name.Variable, "on") in found


def test_block_ends_skip_strings_comments_and_nested_brackets():
    text = "[x = [1, ']', {2: (3)}]  # ] not this\n  y]tail"
    assert text[block_end(text, 0):] == "]tail"
    assert block_end("[never closed", 0) == len("[never closed")


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_examples_highlight_without_errors_and_keep_every_character(path):
    text = path.read_text()
    found = tokens(text)
    assert "".join(value for _, value in found) == text
    assert not [value for token, value in found if token is Error]
    assert any(token in Comment for token, _ in found)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="()[]'\"#;\n -> abc:=*0", max_size=60))
def test_any_text_is_lexed_completely_and_never_raises(text):
    assert "".join(value for _, value in tokens(text)) == text
