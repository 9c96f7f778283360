"""Reading blocks (an event, `[motors.forward(step)]`) run with their variables copied into
an exact dict (by a compiled step, runtime/compiled.py): the rule stays that a variable is
read at the moment of use, whatever assigns it while the block runs."""

from __future__ import annotations

from typing import Any

import pytest

import lrp

# each test twice: with the steps compiled, and interpreted (conftest.py)
pytestmark = pytest.mark.usefixtures("tier")

SETTER = """
(var x := [1])
(var setx := [lambda value: globals().__setitem__('x', value)])
(machine m
  (state s)
  (event e [seen.append(x) or setx(x + 4) or seen.append(x) or False])
  (on e s -> s))
(spawn m s)
"""


def test_a_function_kept_by_the_program_assigns_a_variable_the_block_then_reads() -> None:
    seen: list[Any] = []
    it = lrp.Interpreter(SETTER, bindings={"seen": seen}, clock=lrp.ManualClock())
    it.step()
    assert seen == [1, 5]
    it.step()
    assert seen == [1, 5, 5, 9]
    assert it.variables()["x"] == 9


CALLBACK = """
(var x := [1])
(machine m
  (var y := [10])
  (state s (running [seen.append((x, y)) or poke() or seen.append((x, y))]))
  (event e [seen.append(x) or False])
  (on e s -> s))
(spawn m s)
"""


def test_set_variable_from_a_host_callback_inside_a_block_is_seen_at_once() -> None:
    seen: list[Any] = []
    holder: dict[str, lrp.Interpreter] = {}

    def poke() -> None:
        it = holder["it"]
        it.set_variable("x", it.variables()["x"] + 1)
        it.set_variable("y", 20, instance="m")

    it = lrp.Interpreter(CALLBACK, bindings={"seen": seen, "poke": poke},
                         clock=lrp.ManualClock())
    holder["it"] = it
    it.step()
    assert seen == [1, (1, 10), (2, 20)]
    it.step()
    assert seen[3:] == [2, (2, 20), (3, 20)]


def test_reading_blocks_follow_assignments_of_other_blocks_and_updates() -> None:
    source = """
(var limit := [3])
(machine m
  (var count := [0])
  (state counting (running [count = count + 1]))
  (event full [count >= limit])
  (on full counting -> done)
  (state done (running [seen.append(count * limit)])))
(spawn m counting)
"""
    seen: list[Any] = []
    it = lrp.Interpreter(source, bindings={"seen": seen}, clock=lrp.ManualClock())
    for _ in range(5):
        it.step()
    assert it.active_states() == ["m/done"]
    assert seen[0] == 9
    it.set_variable("limit", 7)
    it.step()
    assert seen[-1] == 21
    result = it.update(source.replace("(var limit := [3])", "(var limit := [3]) (var k := [2])")
                       .replace("seen.append(count * limit)", "seen.append(count * limit * k)"))
    assert result.applied
    it.step()
    assert seen[-1] == 3 * 7 * 2


def test_a_variable_shadowing_a_host_binding_is_read_from_the_variable() -> None:
    source = """
(var light := [5])
(machine m
  (state s (running [seen.append(light)])))
(spawn m s)
"""
    seen: list[Any] = []
    it = lrp.Interpreter(source, bindings={"seen": seen, "light": "host"},
                         clock=lrp.ManualClock())
    it.step()
    it.set_variable("light", 6)
    it.step()
    assert seen == [5, 6]
