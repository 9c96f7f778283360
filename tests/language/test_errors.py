"""Diagnostics as small values: codes shared with the runtime, excerpts rendered late from
the text and clipped around the column."""

from __future__ import annotations

import pytest

import lrp
from lrp.language.check import check
from lrp.language.errors import EXCERPT_WIDTH, Codes, Diagnostic, Span, excerpt
from lrp.runtime.records import NotificationKind


def test_a_single_line_ten_thousand_level_program_gives_a_short_excerpt():
    deep = "(machine m (state s " * 10_000 + ")" * 20_000
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse(deep, "deep.lrp")
    rendered = str(caught.value)
    headline, line, carets = rendered.splitlines()[:3]
    assert headline.startswith(f"deep.lrp:1:{caught.value.column}: error:")
    assert len(rendered) < 400
    assert len(line) <= 4 + EXCERPT_WIDTH + 2 * len("...")
    assert line.strip().startswith("...") and line.endswith("...")
    column = caught.value.column
    assert line[carets.index("^")] == deep[column - 1]


def test_the_excerpt_of_a_long_line_keeps_the_caret_under_the_column():
    text = "x" * 500 + "HERE" + "y" * 500
    line, carets = excerpt(text, 1, 501, 4).splitlines()
    assert line[carets.index("^"):carets.index("^") + 4] == "HERE"
    assert carets.strip() == "^^^^"


def test_a_short_line_is_not_clipped_and_tabs_keep_the_caret_aligned():
    line, carets = excerpt("\t(state a) bad", 1, 12, 3).splitlines()
    assert line == "            (state a) bad"
    assert line[carets.index("^"):] == "bad"


def test_source_takes_no_part_in_equality_or_repr():
    text = "(machine m (state a) (eps a -> b)) (spawn m a)\n;" + "#" * 10_000 + "\n"
    [first] = check(lrp.parse(text, "a.lrp"))
    [second] = check(lrp.parse(text.replace("#" * 10_000, "# other"), "a.lrp"))
    assert first == second
    assert "#" not in repr(first) and len(repr(first)) < 500
    assert first.render() == str(first) and "(eps a -> b)" in str(first)
    bare = Diagnostic("error", "m", 1, 31, "a.lrp", width=1)
    assert "(eps a -> b)" in bare.render(text) and "(eps" not in str(bare)


def test_syntax_errors_carry_the_syntax_error_code_and_an_exact_region():
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        lrp.parse("(machine m (stat a))")
    diagnostic = caught.value.diagnostic
    assert diagnostic.code == Codes.SYNTAX_ERROR
    assert diagnostic.region == Span(1, 13, 1, 17)


@pytest.mark.parametrize(("text", "code"), [
    ("(machine m (state a) (eps a -> nowhere)) (spawn m a)", NotificationKind.MISSING_STATE),
    ("(machine m (state a) (on ghost a -> a)) (spawn m a)", NotificationKind.MISSING_EVENT),
    ("(machine m (state a)) (spawn m zz)", NotificationKind.MISSING_STATE),
    ("(machine m (state a)) (spawn ghost a) (spawn m a)", NotificationKind.MISSING_MACHINE),
])
def test_checker_codes_are_the_runtime_notification_kinds(text, code):
    [diagnostic] = [d for d in check(lrp.parse(text)) if d.severity == "error"]
    assert diagnostic.code == code
    it = lrp.Interpreter(lrp.parse(text), clock=lrp.ManualClock())
    it.step()
    assert code in [n.kind for n in it.notifications]


def test_every_checker_diagnostic_has_a_code_and_the_span_it_reports():
    text = ("(machine m (state a) (state b) (event e [True]) (eps a -> c))\n"
            "(machine lone (state z))\n(spawn m a) (spawn m a)\n")
    found = check(lrp.parse(text))
    codes = {d.code for d in found}
    assert codes >= {Codes.MISSING_STATE, Codes.UNREACHABLE_STATE, Codes.UNUSED_EVENT,
                     Codes.UNSPAWNED_MACHINE, Codes.DUPLICATE_SPAWN}
    for diagnostic in found:
        assert diagnostic.span is not None
        assert (diagnostic.span.line, diagnostic.span.column) == (
            diagnostic.line, diagnostic.column)
