"""One-line reading blocks run as real functions in compiled steps (runtime/block_functions.py):
same value, same names, same failure positions as their module code."""

from __future__ import annotations

from typing import Any

import pytest

import lrp
from lrp import NotificationKind as Kind
from lrp.language.blocks import program_blocks
from lrp.runtime.block_functions import function_code

# each test twice: with the steps compiled, and interpreted (conftest.py)
pytestmark = pytest.mark.usefixtures("tier")


def blocks_of(source: str) -> dict[str, Any]:
    return {block.source: block for block in program_blocks(lrp.parse(source, "f.lrp"))}


def test_only_one_line_blocks_of_expressions_that_bind_nothing_get_a_function():
    found = blocks_of("""
(var x := [1])
(machine m
  (state s (running [a.b(x); c.d(x)  ]) (onexit [x = x + 1]))
  (state t (running [
    a.b(x)]))
  (state u (running [print(dir())]))
  (event e [  (1/0) and\tx]))
(spawn m s)
""")
    assert function_code(found["a.b(x); c.d(x)  "]) is not None
    assert function_code(found["1"]) is not None
    assert function_code(found["x = x + 1"]) is None  # binds a name
    assert function_code(found["\n    a.b(x)"]) is None  # more than one line
    assert function_code(found["print(dir())"]) is None  # sees its caller's names
    assert function_code(found["  (1/0) and\tx"]) is None  # a tab: dedenting could differ


def test_the_function_keeps_the_file_lines_and_the_module_name():
    block = blocks_of("\n\n(machine m (state s (running [motors.forward(step)])))")[
        "motors.forward(step)"]
    code = function_code(block)
    assert code is not None and block.code.tail is not None
    assert code.co_filename == block.code.tail.co_filename == "f.lrp"
    assert code.co_name == "<module>"
    assert {line for _, _, line in code.co_lines() if line} == {3}


def test_a_failure_in_a_compiled_one_line_event_is_located_as_in_the_general_code():
    source = """
(var limit := [10])
(machine m
  (state low)
  (state high)
  (event up [sensor() > limit +   missing])
  (on up low -> high t-up))
(spawn m low)
"""
    it = lrp.Interpreter(source, bindings={"sensor": lambda: 5}, clock=lrp.ManualClock())
    it.step()
    problem = [n for n in it.notifications if n.kind == Kind.UNKNOWN_NAME]
    assert [(n.line, n.column) for n in problem] == [(6, 35)]


def test_a_one_line_action_and_event_see_variables_and_bindings_as_before():
    log: list[Any] = []
    it = lrp.Interpreter("""
(var n := [2])
(machine m
  (state a (running [log.append(n); log.append(len(log))]))
  (state b (running [log.append('b')]))
  (event full [len(log) >= 2 * n])
  (on full a -> b))
(spawn m a)
""", bindings={"log": log}, clock=lrp.ManualClock())
    for _ in range(4):
        it.step()
    assert log == [2, 1, 2, 3, "b"]
    assert it.active_states() == ["m/b"]
