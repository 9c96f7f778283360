"""What the interpreter accepts: a program as text or a parsed `Program` (anything else is a
TypeError saying so), and any real number, `Decimal` included, as an ``ontime`` value."""

from __future__ import annotations

import decimal

import pytest

import lrp

PROGRAM = "(machine m (state a) (state b) (ontime delay a -> b))\n(spawn m a)\n"
EXPECTED = "expects the program's text (a str) or a parsed lrp.Program, got NoneType"


def test_an_interpreter_of_none_is_a_type_error_saying_what_is_expected():
    with pytest.raises(TypeError) as caught:
        lrp.Interpreter(None)  # type: ignore[arg-type]
    assert str(caught.value) == f"Interpreter() {EXPECTED}"


def test_an_update_to_none_is_a_type_error_and_changes_nothing():
    it = lrp.Interpreter(PROGRAM.replace("delay", "10"))
    with pytest.raises(TypeError) as caught:
        it.update(None)  # type: ignore[arg-type]
    assert str(caught.value) == f"update() {EXPECTED}"
    assert it.program_version == 1 and it.active_states() == ["m/a"]


@pytest.mark.parametrize("delay", [decimal.Decimal("20"), decimal.Decimal("20.5")])
def test_a_decimal_ontime_value_is_a_number_of_ms(delay):
    clock = lrp.ManualClock()
    it = lrp.Interpreter(f"(var delay := [d])\n{PROGRAM}", bindings={"d": delay}, clock=clock)
    it.step()
    clock.advance(15)
    it.step()
    assert it.active_states() == ["m/a"]
    clock.advance(10)
    it.step()
    assert it.active_states() == ["m/b"]
    assert it.notifications == []


def test_a_decimal_nan_is_still_refused():
    it = lrp.Interpreter(f"(var delay := [d])\n{PROGRAM}", bindings={"d": decimal.Decimal("NaN")},
                         clock=lrp.ManualClock())
    it.step()
    assert [n.kind for n in it.notifications] == ["bad-timeout"]
    assert "got Decimal('NaN'); it never fires" in it.notifications[0].message
