"""Python's compile warnings in blocks, and numbers the parser must refuse cleanly."""

from __future__ import annotations

import pytest

import lrp
from lrp.language.check import check
from lrp.language.modules import load

WARNED = """(var x := [True])
(machine m
  (state a (running [y = 1if x else 2]))
  (state b (running [
      z = 1 is 1
      q = "\\d"]))
  (eps a -> b))
(spawn m a)
"""


def test_compile_warnings_are_captured_not_printed(capsys):
    program = lrp.parse(WARNED, "w.lrp")  # filterwarnings=error: a leak would fail here
    assert capsys.readouterr().err == ""
    assert program.machines[0].states[0].running is not None


def test_check_reports_compile_warnings_at_their_line_and_column():
    found = [(d.severity, d.code, d.line, d.column, d.message)
             for d in check(lrp.parse(WARNED, "w.lrp")) if d.code == "python-warning"]
    assert found == [
        ("warning", "python-warning", 3, 26,
         "Python SyntaxWarning: invalid decimal literal in block"),
        ("warning", "python-warning", 5, 11,
         'Python SyntaxWarning: "is" with a literal. Did you mean "=="? in block'),
        ("warning", "python-warning", 6, 11,
         "Python DeprecationWarning: invalid escape sequence '\\d' in block"),
    ]


def test_the_interpreter_notifies_compile_warnings_at_start_and_on_updates():
    it = lrp.Interpreter(WARNED, filename="w.lrp")
    assert [(n.kind, n.severity, n.line, n.column) for n in it.notifications] == [
        ("python-warning", "warning", 3, 26), ("python-warning", "warning", 5, 11),
        ("python-warning", "warning", 6, 11)]
    result = it.update("\n" + WARNED.replace("[True])", "[True])\n(var w := [1if x else 0])"))
    assert result.applied
    new = [(n.kind, n.line, n.column, n.message) for n in it.notifications[3:]]
    assert new == [("python-warning", 3, 12,
                    "Python SyntaxWarning: invalid decimal literal in block")]


def test_only_new_and_changed_blocks_are_reported_again_where_they_now_are():
    it = lrp.Interpreter(WARNED, filename="w.lrp")
    it.update(WARNED.replace("(state b", "(state c)\n  (state b"))
    assert len(it.notifications) == 3  # b did not change: its warnings stand
    it.update(WARNED.replace("(state b", "(state c)\n  (state b")
              .replace("z = 1 is 1", "z = 2 is 2"))
    assert [(n.line, n.column) for n in it.notifications[3:]] == [(6, 11), (7, 11)]


def test_a_state_moved_into_another_machine_reports_its_warnings_where_it_now_is():
    it = lrp.Interpreter(WARNED, filename="w.lrp")
    result = it.update(WARNED.replace("  (state b", ")\n(machine n\n  (state b"))
    assert result.applied and "state n/b" in result.added
    assert [(n.kind, n.line, n.column) for n in it.notifications[3:]
            if n.kind == "python-warning"] == [("python-warning", 7, 11),
                                               ("python-warning", 8, 11)]


@pytest.mark.parametrize("text", ["1₅5", "٣", "1٣"])
def test_a_number_with_other_unicode_digits_is_a_syntax_error(text):
    with pytest.raises(lrp.LRPSyntaxError, match="digits other than 0-9") as caught:
        lrp.parse(f"(machine m (state a) (state b) (ontime {text} a -> b))")
    assert (caught.value.line, caught.value.column) == (1, 40)


def test_a_timeout_too_long_for_int_is_a_syntax_error():
    with pytest.raises(lrp.LRPSyntaxError, match="too large"):
        lrp.parse("(machine m (state a) (ontime " + "9" * 5000 + " a -> a))")


MODULE = "(export m)\n(machine m\n\t(state a (running [y = 1if x else 2]))\n  (state b))\n"
IMPORTER = "(import 'parts.lrp')\n(var x := [True]) ; a line longer than the module's lines\n" \
           "(spawn m a)\n"


def test_warnings_in_an_imported_module_point_at_the_module_file(tmp_path):
    """Line 3 of the module starts with a tab: its column (25, the "1") counts the tab as
    one character of the module's line, whatever line 3 of the importing file holds."""
    (tmp_path / "parts.lrp").write_text(MODULE)
    main = tmp_path / "main.lrp"
    main.write_text(IMPORTER)
    module = str(tmp_path / "parts.lrp")
    program = load(str(main))
    [finding] = [d for d in check(program) if d.code == "python-warning"]
    assert finding.headline() == (
        f"{module}:3:25: warning: Python SyntaxWarning: invalid decimal literal in block")
    assert "1if" in str(finding)  # the excerpt is the module's line
    it = lrp.Interpreter(program)
    assert [(n.kind, n.file, n.line, n.column) for n in it.notifications] == [
        ("python-warning", module, 3, 25)]
