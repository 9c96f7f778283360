"""Kept namespaces (runtime/namespaces.py): a simple block runs in its instance's namespace,
kept from step to step, and must still see every variable as it is at the moment of use."""

from __future__ import annotations

import builtins

from lrp.language import parse
from lrp.runtime.namespaces import InstanceNamespace, initial_names, is_simple

from .helpers import steps


def _block(source: str):  # the running block of the first state of the first machine
    return parse(f"(machine m (state s (running [\n{source}]))) (spawn m s)").machines[0] \
        .states[0].running


def test_only_blocks_that_cannot_keep_their_namespace_are_simple():
    assert is_simple(_block("motors.forward(step)").code)
    assert is_simple(_block("count = count + 1; tmp = 2").code)
    for kept in ("f = lambda: x", "def g():\n    return x", "[i for i in range(3)]",
                 "sum(i for i in range(3))", "class C:\n    pass", "globals()['x'] = 1",
                 "exec('x = 1')"):
        assert not is_simple(_block(kept).code), kept


def test_a_kept_namespace_reads_variables_live_and_writes_them_where_they_are_declared():
    inner: dict[str, object] = {"n": 1}
    globals_: dict[str, object] = {"x": 10, "light": "the variable"}
    namespace = InstanceNamespace(initial_names({"__builtins__": builtins, "light": "host"}),
                                  (inner, globals_), epoch=1)
    assert "light" not in namespace and namespace["len"] is len  # shadowed; builtins kept
    exec(compile("n = n + x; light = light + '!'; tmp = 3", "<t>", "exec"), namespace)
    assert inner == {"n": 11} and globals_["light"] == "the variable!"
    assert namespace["tmp"] == 3
    namespace.forget(["n", "light", "tmp"])
    assert "tmp" not in namespace and "n" not in namespace and "light" not in namespace
    globals_["x"] = 99  # changed from outside: the next read sees it
    assert eval("x", namespace) == 99


def test_a_variable_shadowing_a_host_binding_stays_the_variable_after_assignments(make):
    seen: list[object] = []
    it = make("(var light := ['v']) (machine m (state s (running [light = light + '!';"
              " seen.append(light)]))) (spawn m s)", seen=seen, light="host light")
    steps(it, 2)
    assert seen == ["v!", "v!!"] and it.variables() == {"light": "v!!"}


def test_a_host_binding_deleted_by_a_block_is_back_for_the_next_execution(make):
    seen: list[object] = []
    it = make("(machine m (state s (running [seen.append(light); del light]))) (spawn m s)",
              seen=seen, light="host light")
    steps(it, 2)
    assert seen == ["host light", "host light"] and it.notifications == []


def test_a_simple_block_sees_a_global_another_instance_changed_in_the_same_step(make):
    seen: list[object] = []
    it = make("""
        (var level := [0])
        (machine writer (state w (running [level = level + 1])))
        (machine reader (state r (running [seen.append(level)])))
        (spawn writer w) (spawn reader r)""", seen=seen)
    steps(it, 3)
    assert seen == [1, 2, 3]


def test_a_simple_block_sees_set_variable_at_once(make):
    seen: list[object] = []
    it = make("(var speed := [1]) (machine m (var gain := [2])"
              " (state s (running [seen.append(speed * gain)]))) (spawn m s)", seen=seen)
    it.step()
    it.set_variable("speed", 5)
    it.step()
    it.set_variable("gain", 10, instance="m")
    it.step()
    assert seen == [2, 10, 50]


def test_a_simple_block_sees_an_outer_instances_variable_changed_by_its_block(make):
    seen: list[object] = []
    it = make("""
        (machine outer (var phase := [0])
          (state s
            (running [phase = phase + 1])
            (machine inner (state i (running [seen.append(phase)])))
            (onentry (spawn inner i))))
        (spawn outer s)""", seen=seen)
    steps(it, 3)
    assert seen == [1, 2, 3]


def test_a_host_callback_changing_a_variable_mid_block_is_seen_by_the_rest_of_the_block(make):
    holder: dict[str, object] = {}
    seen: list[object] = []

    def poke() -> None:
        holder["it"].set_variable("speed", 7)  # type: ignore[attr-defined]

    it = make("(var speed := [1]) (machine m (state a (running [poke(); seen.append(speed)])))"
              " (spawn m a)", poke=poke, seen=seen)
    holder["it"] = it
    it.step()
    assert seen == [7]


def test_locals_of_a_simple_block_are_forgotten_even_a_host_bindings_or_builtins_name(make):
    seen: list[object] = []
    it = make("""(machine m (state s (running [
        seen.append((light, len))
        light = "mine"
        len = 3
        try:
            seen.append(scratch)
        except NameError:
            seen.append("unbound")
        scratch = 1])))
        (spawn m s)""", seen=seen, light="host light")
    steps(it, 2)
    assert seen == [("host light", len), "unbound", ("host light", len), "unbound"]
    assert it.notifications == []


def test_a_live_update_adding_a_variable_that_shadows_a_host_binding_is_seen(make):
    seen: list[object] = []
    source = "(machine m (state s (running [seen.append(light)]))) (spawn m s)"
    it = make(source, seen=seen, light="host light")
    it.step()
    it.update("(var light := ['a variable']) " + source)
    it.step()
    it.update(source)  # and removed again: the host binding shows through once more
    it.step()
    assert seen == ["host light", "a variable", "host light"]


def test_a_variable_reinitialised_by_a_live_update_is_read_with_its_new_value(make):
    seen: list[object] = []
    source = "(var gain := [2]) (machine m (state s (running [seen.append(gain)]))) (spawn m s)"
    it = make(source, seen=seen)
    it.step()
    it.update(source.replace("[2]", "[3]"))
    it.step()
    assert seen == [2, 3]


def test_a_restart_gives_simple_blocks_the_fresh_values(make):
    seen: list[object] = []
    it = make("(var n := [0]) (machine m (state s (running [n = n + 1; seen.append(n)])))"
              " (spawn m s)", seen=seen)
    steps(it, 2)
    it.restart()
    it.step()
    assert seen == [1, 2, 1]


def test_a_lambda_made_by_a_block_still_reads_live_values_when_called_later(make):
    kept: list[object] = []
    it = make("(var x := [1]) (machine m (state s (onentry [keep(lambda: x * 10)])"
              " (running [x = x + 1]))) (spawn m s)", keep=kept.append)
    steps(it, 2)
    assert kept[0]() == 30  # type: ignore[operator]
    it.set_variable("x", 7)
    assert kept[0]() == 70  # type: ignore[operator]


def test_the_running_block_is_one_object_for_the_whole_run(make):
    answers: list[object] = []
    holder: dict[str, object] = {}

    def ask() -> None:
        interpreter = holder["it"]
        answers.append(interpreter.running_block())  # type: ignore[attr-defined]
        answers.append(interpreter.running_block())  # type: ignore[attr-defined]

    it = make("(machine m (state s (running [ask()]))) (spawn m s)", ask=ask)
    holder["it"] = it
    steps(it, 2)
    first, again, second, _ = answers
    assert first is again and first is not second
    assert first.where == "running of state 's'" and first.path == "m"  # type: ignore[union-attr]
    assert it.running_block() is None
