"""Values dropped from variables are reported once, after the step, update or restart."""

from __future__ import annotations

import lrp


class Handle:
    def __init__(self, name: str) -> None:
        self.name = name

    def __repr__(self) -> str:
        return f"Handle({self.name})"


def watched(program: str) -> tuple[lrp.Interpreter, list[str]]:
    interpreter = lrp.Interpreter(program, {"Handle": Handle}, lrp.ManualClock())
    released: list[str] = []
    interpreter.on_release((Handle,), lambda value: released.append(value.name))
    return interpreter, released


PROGRAM = """
(var a := [Handle("a1")])
(var keep := [3])
(machine m
  (var inner := [Handle("inner")])
  (state s)
  (state t)
  (on [False] s -> t))
(spawn m s)
"""


def test_a_changed_initialiser_releases_the_old_value():
    interpreter, released = watched(PROGRAM)
    interpreter.update(PROGRAM.replace('"a1"', '"a2"'))
    assert released == ["a1"]
    assert interpreter.variables()["a"].name == "a2"


def test_a_removed_variable_releases_its_value():
    interpreter, released = watched(PROGRAM)
    interpreter.update(PROGRAM.replace('(var a := [Handle("a1")])\n', ""))
    assert released == ["a1"]


def test_a_restart_releases_every_handle_it_replaces():
    interpreter, released = watched(PROGRAM)
    interpreter.restart()
    assert sorted(released) == ["a1", "inner"]


def test_a_stopped_instance_releases_its_variables():
    interpreter, released = watched(PROGRAM)
    interpreter.update(PROGRAM.replace("(spawn m s)\n", ""))
    assert released == ["inner"]


def test_a_value_still_held_by_another_variable_is_not_released():
    program = '(var a := [Handle("x")])\n(var b := [a])\n'
    interpreter, released = watched(program)
    interpreter.update('(var b := [a])\n(var a := [3])\n')
    assert released == []
    interpreter.update('(var a := [3])\n')
    assert released == ["x"]


def test_values_of_other_types_are_not_watched_and_steps_alone_release_nothing():
    interpreter, released = watched(PROGRAM)
    for _ in range(5):
        interpreter.step()
    interpreter.update(PROGRAM.replace("[3]", "[4]"))
    assert released == []


def test_a_thousand_edits_release_a_thousand_values_and_hold_one():
    interpreter, released = watched(PROGRAM)
    for n in range(1000):
        interpreter.update(PROGRAM.replace('"a1"', f'"e{n}"'))
        interpreter.step()
    assert len(released) == 1000 and len(set(released)) == 1000
    assert interpreter.variables()["a"].name == "e999"
