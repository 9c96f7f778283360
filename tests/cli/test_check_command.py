"""``lrp check``: diagnostics in the compiler format; exit statuses with and without --strict."""

from __future__ import annotations

from pathlib import Path

import pytest

from .helpers import invoke, lrp_process

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CLEAN = "(machine m (state a) (state b) (eps a -> b))\n(spawn m a)\n"
WARNING = "(machine m (state a) (state b))\n(spawn m a)\n"
ERROR = "(machine m (state a) (eps a -> c))\n(spawn m a)\n"
SYNTAX = "(machine m (state a)\n"


@pytest.mark.parametrize(("text", "strict", "status"), [
    (CLEAN, False, 0), (CLEAN, True, 0),
    (WARNING, False, 0), (WARNING, True, 1),
    (ERROR, False, 1), (ERROR, True, 1),
    (SYNTAX, False, 1), (SYNTAX, True, 1),
])
def test_exit_status(write, text, strict, status):
    result = invoke("check", write(text), *(["--strict"] if strict else []))
    assert result.exit_code == status


def test_a_clean_program(write):
    path = write(CLEAN)
    assert invoke("check", path).stdout == f"{path}: no problems found\n"


def test_warnings_are_listed_and_fail_only_with_strict(write):
    path = write(WARNING)
    lines = [
        f"{path}:1:29: warning: unreachable state 'b' in machine 'm'",
        "    (machine m (state a) (state b))",
        "                                ^",
        "  no spawn of 'm' starts in it and no transition from a reachable state leads to it",
    ]
    assert invoke("check", path).stdout.splitlines() == [*lines, f"{path}: 1 warning"]
    assert invoke("check", path, "--strict").stdout.splitlines() == [
        *lines, f"{path}: 1 warning (--strict: warnings fail)"
    ]


def test_errors_and_warnings_are_counted(write):
    path = write(ERROR + "(machine other (state x))\n")
    stdout = invoke("check", path).stdout
    assert f"{path}:1:32: error: unknown state 'c' in transition 'a->c'" in stdout
    assert f"{path}:3:10: warning: machine 'other' is never spawned" in stdout
    assert stdout.endswith(f"{path}: 1 error, 1 warning\n")


def test_a_syntax_error(write):
    path = write(SYNTAX)
    result = invoke("check", path)
    assert result.stdout == (
        f"{path}:1:1: error: unclosed '(' of this machine 'm': the file ends before its ')'\n"
        "    (machine m (state a)\n"
        "    ^\n"
        f"{path}: 1 syntax error\n"
    )


def test_the_examples_are_clean_even_with_strict():
    for path in sorted(EXAMPLES.glob("*.lrp")):
        result = invoke("check", path, "--strict")
        assert result.exit_code == 0, result.stdout


def test_check_in_a_real_process(write):
    path = write(ERROR)
    done = lrp_process("check", path)
    assert done.returncode == 1
    assert done.stdout.startswith(f"{path}:1:32: error: unknown state 'c' in transition 'a->c'\n")
    assert "Traceback" not in done.stderr


def test_lrp_check_and_lrp_parse_agree_on_a_block_s_syntax_error_column(write):
    """The file exists on disk: CPython must not re-read its line to place the column."""
    import lrp

    text = "(machine m\n  (state b)\n\t(state a (running [x = 1;\ty = motors.forward(]))\n" \
           "  (eps a -> b))\n(spawn m a)\n"
    path = write(text)
    column = text.split("\n")[2].index("(]") + 1
    assert invoke("check", path).stdout.startswith(
        f"{path}:3:{column}: error: Python SyntaxError in block: '(' was never closed")
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(text, str(path))
    assert (caught.value.line, caught.value.column) == (3, column)
