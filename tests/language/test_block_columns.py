"""Python syntax errors in blocks are reported at the character column of the `.lrp` line,
computed from the block's own text, whether or not the program's file exists on disk (CPython
would otherwise re-read line k of the real file and convert the offset with that line)."""

from __future__ import annotations

import pytest

import lrp

CASES = [
    # (line 3 of the program, the 1-based column of the error in that line)
    ("  (state a (running [motors.forward(]))", "motors.forward(", 14),
    ("\t(state a (running [x = ) ]))", "x = )", 4),  # tab before the block: not expanded
    ("  (state a (running [x = 1;\ty = ) ]))", "y = )", 4),  # tab inside the block
    ("  (state a (running [é = 1; y = )]))", "y = )", 4),  # one character, two bytes
    ("  (state a (running [é = 1; return 5]))", "return", 0),  # a compiler error (bytes)
]


def program(third_line: str) -> str:
    return f"(machine m\n  (state b)\n{third_line}\n  (eps a -> b))\n(spawn m a)\n"


def expected_column(third_line: str, marker: str, into: int) -> int:
    return third_line.index(marker) + into + 1


def error_of(text: str, filename: str) -> lrp.LRPSyntaxError:
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(text, filename)
    return caught.value


@pytest.mark.parametrize(("third_line", "marker", "into"), CASES)
def test_the_column_is_the_character_column_with_or_without_a_file_on_disk(
    tmp_path, monkeypatch, third_line, marker, into
):
    text = program(third_line)
    # A file whose line 3 is much shorter than the program's: CPython used to read it.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robot.lrp").write_text("x\ny\nz\n")
    column = expected_column(third_line, marker, into)
    assert (error_of(text, "robot.lrp").line, error_of(text, "robot.lrp").column) == (3, column)
    assert error_of(text, "<program>").column == column


def test_an_indentation_error_points_at_the_misindented_statement(tmp_path, monkeypatch):
    text = "(machine m\n  (state a (running [x = 1\n        y = 2]))\n" \
           "  (state b (running [\n    if x:\n    y = 1]))\n  (eps a -> b))\n(spawn m a)\n"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robot.lrp").write_text(text)
    error = error_of(text, "robot.lrp")
    assert error.message == "Python IndentationError in block: unexpected indent"
    assert (error.line, error.column) == (2, text.split("\n")[1].index("x = 1") + 1)
    assert "indented relative to the text right after '['" in str(error)
    second = error_of(text.replace("[x = 1\n        y = 2]", "[x = 1]"), "robot.lrp")
    assert second.message.startswith("Python IndentationError in block: expected an indented")
    assert (second.line, second.column) == (5, 5)  # at "y = 1"


def test_block_code_still_carries_the_program_s_file_name_and_lines(tmp_path):
    text = "(machine m\n  (state a (running [\n    def f():\n        return 1\n    f()])))\n"
    block = lrp.parse(text, "robot.lrp").machines[0].states[0].running
    assert block is not None and block.code.tail is not None and block.code.body is not None
    assert block.code.body.co_filename == "robot.lrp"
    nested = [c for c in block.code.body.co_consts if hasattr(c, "co_filename")]
    assert [(c.co_filename, c.co_firstlineno) for c in nested] == [("robot.lrp", 3)]
