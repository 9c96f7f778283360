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


CONTAINERS = """
(var many := [[Handle("l0"), Handle("l1")]])
(var named := [{"left": Handle("d0"), "deep": [(Handle("d1"),)]}])
(var thing := [Box(Handle("o0"))])
(machine m (state s) (state t) (on [False] s -> t))
(spawn m s)
"""


class Box:
    def __init__(self, inner: object) -> None:
        self.inner = inner


def watched_with_box(program: str) -> tuple[lrp.Interpreter, list[str]]:
    interpreter = lrp.Interpreter(program, {"Handle": Handle, "Box": Box}, lrp.ManualClock())
    released: list[str] = []
    interpreter.on_release((Handle,), lambda value: released.append(value.name))
    return interpreter, released


def test_handles_inside_lists_dicts_tuples_and_objects_are_released_with_their_variable():
    interpreter, released = watched_with_box(CONTAINERS)
    interpreter.step()
    assert released == []
    interpreter.update(CONTAINERS.replace('(var many := [[Handle("l0"), Handle("l1")]])\n', "")
                       .replace('(var thing := [Box(Handle("o0"))])\n', ""))
    assert sorted(released) == ["l0", "l1", "o0"]
    interpreter.restart()
    assert sorted(released) == ["d0", "d1", "l0", "l1", "o0"]


def test_a_handle_a_block_takes_out_of_a_list_is_released_after_that_step():
    program = ('(var many := [[Handle("a"), Handle("b")]])\n'
               '(machine m (state s (running [\nif len(many) > 1:\n    many.pop()])))\n'
               '(spawn m s)\n')
    interpreter, released = watched_with_box(program)
    assert released == []
    interpreter.step()
    assert released == ["b"]
    interpreter.step()
    assert released == ["b"]


def test_a_handle_moved_from_a_list_to_a_variable_is_still_held():
    program = '(var many := [[Handle("a")]])\n(var one := [None])\n'
    interpreter, released = watched_with_box(program)
    interpreter.update('(var many := [[Handle("a")]])\n(var one := [many[0]])\n')
    interpreter.update('(var one := [many[0]])\n(var many := [[]])\n')
    assert released == []
    assert interpreter.variables()["one"].name == "a"


def test_a_cycle_and_a_walk_cut_short_never_release_a_held_handle():
    from lrp.runtime import holdings

    grow = ('(machine m (state s (running [\nif len(big) < 5:\n    big.extend([0] * 20000)\n'
            '    loop.append(loop)])))')
    program = ('(var loop := [[Handle("c")]])\n(var big := [[Handle("far")]])\n'
               f'{grow}\n(spawn m s)\n')
    interpreter, released = watched_with_box(program)
    interpreter.step()  # big grows past the walk's budget, loop holds itself
    assert len(interpreter.variables()["big"]) > holdings.BUDGET
    assert interpreter.variables()["loop"][1] is interpreter.variables()["loop"]
    for _ in range(3):
        interpreter.step()
    assert released == []  # "far" may still be held: it is not released
    interpreter.update(program.replace('"c"', '"c2"'))
    assert released == []  # "c" might be inside the big list now: kept until it is known
    interpreter.update(program.replace('(var big := [[Handle("far")]])\n', '(var big := [[]])\n')
                       .replace('"c"', '"c2"'))
    assert sorted(released) == ["c", "far"]
