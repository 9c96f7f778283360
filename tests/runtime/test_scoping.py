"""Scoping, rules R1-R4: variables per instance, name lookup, write-through, lexical events."""

from __future__ import annotations

import pytest

from lrp import NotificationKind as Kind

from .helpers import kinds, only, steps

# -- R1: globals and machine variables -----------------------------------------------------


def test_R1_globals_are_initialised_in_textual_order_each_seeing_the_earlier_ones(make):
    it = make("(var a := [1]) (var b := [a + 1]) (var c := [a + b])")
    assert it.variables() == {"a": 1, "b": 2, "c": 3}


def test_R1_an_initialiser_does_not_see_variables_declared_after_it(make):
    it = make("(var a := [b]) (var b := [1])")
    assert it.variables() == {"a": None, "b": 1}
    assert "name 'b' is not defined" in only(it, Kind.UNKNOWN_NAME).message


def test_R1_machine_variable_initialisers_see_earlier_machine_vars_and_globals(make):
    it = make("""
        (var base := [10])
        (machine m (var a := [base + 1]) (var b := [a * 2]) (var c := [d]) (var d := [0])
          (state s))
        (spawn m s)""")
    assert it.variables("m") == {"a": 11, "b": 22, "c": None, "d": 0}


def test_R1_reinitialises_machine_variables_on_respawn(make):
    it = make("""
        (var go := [False])
        (machine outer
          (state on (onentry (spawn counter counting)))
          (state off)
          (on [go] on -> off)
          (on [not go] off -> on))
        (machine counter (var n := [0]) (state counting (running [n = n + 1])))
        (spawn outer on)""")
    steps(it, 3)
    assert it.variables("outer/on/counter") == {"n": 3}
    it.set_variable("go", True)
    it.step()
    assert it.active_states() == ["outer/off"]
    it.set_variable("go", False)
    it.step()
    assert it.variables("outer/on/counter") == {"n": 0}


def test_R1_machine_variables_are_discarded_with_their_instance(make):
    it = make("""
        (machine outer (state on (onentry (spawn inner i))) (state off) (eps on -> off))
        (machine inner (var v := [1]) (state i))
        (spawn outer on)""")
    assert it.variables("outer/on/inner") == {"v": 1}
    it.step()
    with pytest.raises(KeyError, match="no live instance 'outer/on/inner'"):
        it.variables("outer/on/inner")


def test_R1_each_instance_of_a_machine_has_its_own_variables(make):
    it = make("""
        (machine left (state s (onentry (spawn worker w))))
        (machine right (state s (onentry (spawn worker w))))
        (machine worker (var n := [0]) (state w))
        (spawn left s) (spawn right s)""")
    it.set_variable("n", 5, instance="left/s/worker")
    assert it.variables("left/s/worker") == {"n": 5}
    assert it.variables("right/s/worker") == {"n": 0}


# -- R2: name lookup -----------------------------------------------------------------------


def test_R2_innermost_instance_shadows_enclosing_instances_which_shadow_globals(make):
    seen: list[object] = []
    it = make("""
        (var x := ["global"]) (var only_global := ["g"])
        (machine outer (var x := ["outer"]) (var only_outer := ["o"])
          (state s
            (machine inner (var x := ["inner"])
              (state i (running [seen.append((x, only_outer, only_global))])))
            (onentry (spawn inner i))
            (running [seen.append(x)])))
        (spawn outer s)""", seen=seen)
    it.step()
    assert seen == ["outer", ("inner", "o", "g")]


def test_R2_lookup_is_lexical_a_machine_spawned_elsewhere_does_not_see_its_owner(make):
    it = make("""
        (machine owner (var secret := [1]) (state s (onentry (spawn guest g))))
        (machine guest (state g (running [secret])))
        (spawn owner s)""")
    it.step()
    assert "name 'secret' is not defined" in only(it, Kind.UNKNOWN_NAME).message


def test_R2_names_assigned_earlier_in_the_block_come_first(make):
    seen: list[object] = []
    it = make("(var x := [1]) (machine m (state s (running [light = 'mine'; seen.append(light)])))"
              " (spawn m s)", seen=seen, light="host light")
    it.step()
    assert seen == ["mine"]


def test_R2_globals_shadow_host_bindings_which_shadow_builtins(make):
    seen: list[object] = []
    it = make("(var light := ['global light']) (machine m (state s "
              "(running [seen.append((light, len('abc'), abs(-2)))]))) (spawn m s)",
              seen=seen, light="host light", len=lambda text: "host len")
    it.step()
    assert seen == [("global light", "host len", 2)]


def test_R2_lrp_helper_is_bound_and_a_variable_named_lrp_shadows_it(make, clock):
    seen: list[object] = []
    clock.advance(250)
    it = make("(machine m (state s (running [seen.append(lrp.now())]))) (spawn m s)", seen=seen)
    it.step()
    assert seen == [0.0]  # interpreter time starts at 0 when the interpreter is made
    shadowed = make("(var lrp := ['mine']) (machine m (state s (running [seen.append(lrp)])))"
                    " (spawn m s)", seen=seen)
    shadowed.step()
    assert seen[-1] == "mine"


def test_R2_lrp_now_is_interpreter_time_in_ms(make, clock):
    seen: list[float] = []
    it = make("(machine m (state s (running [seen.append(lrp.now())]))) (spawn m s)", seen=seen)
    clock.advance(120)
    it.step()
    assert seen == [120.0] and it.time() == 120.0


# -- R3: assignments -----------------------------------------------------------------------


def test_R3_assignment_at_top_level_writes_through_to_a_global(make):
    it = make("(var count := [0]) (machine m (state s (running [count = count + 1]))) (spawn m s)")
    steps(it, 3)
    assert it.variables()["count"] == 3


def test_R3_assignment_updates_the_variable_where_it_is_declared(make):
    it = make("""
        (var x := [0]) (var g := [0])
        (machine outer (var x := [100])
          (state s
            (machine inner (state i (running [x = x + 1; g = g + 1])))
            (onentry (spawn inner i))))
        (spawn outer s)""")
    steps(it, 2)
    assert it.variables("outer") == {"x": 102}
    assert it.variables() == {"x": 0, "g": 2}
    assert it.variables("outer/s/inner") == {}


def test_R3_other_names_are_local_to_one_execution(make):
    seen: list[object] = []
    it = make("""(machine m (state s (running [
        try:
            seen.append(scratch)
        except NameError:
            seen.append("unbound")
        scratch = 1])))
        (spawn m s)""", seen=seen)
    steps(it, 2)
    assert seen == ["unbound", "unbound"]
    assert it.notifications == []


def test_R3_locals_do_not_leak_from_one_block_into_another(make):
    it = make("(var out := [0]) (machine m (state s (onentry [tmp = 5]) (running [out = tmp])))"
              " (spawn m s)")
    it.step()
    assert it.variables()["out"] == 0
    assert "name 'tmp' is not defined" in only(it, Kind.UNKNOWN_NAME).message


def test_R3_comprehensions_lambdas_and_nested_functions_see_variables(make):
    it = make("""
        (var step := [3]) (var a := [0]) (var b := [0]) (var c := [0]) (var d := [0])
        (machine m (var k := [2])
          (state s (running [
            a = sum(x for x in range(step))
            b = [step * i for i in range(k)]
            c = (lambda: step + k)()
            def f(n):
                return n * step * k
            d = f(1)])))
        (spawn m s)""")
    it.step()
    assert it.variables() == {"step": 3, "a": 3, "b": [0, 3], "c": 5, "d": 6}
    assert it.notifications == []


def test_R3_assignment_inside_a_nested_function_follows_pythons_rules(make):
    it = make("""
        (var step := [1]) (var out := [0])
        (machine m (state s (running [
            def local_only():
                step = 99
                return step
            out = local_only()])))
        (spawn m s)""")
    it.step()
    assert it.variables() == {"step": 1, "out": 99}


def test_R3_assigning_the_name_of_a_host_binding_is_local_to_that_execution(make, robot):
    seen: list[object] = []
    it = make("(machine m (state s (running [seen.append(light); light = None])))"
              " (spawn m s)", seen=seen, light=robot.light)
    steps(it, 2)
    assert seen == [robot.light, robot.light]


def test_R3_in_place_mutation_of_a_variable_is_kept(make):
    it = make("(var items := [[]]) (machine m (state s (running [items.append(len(items))])))"
              " (spawn m s)")
    steps(it, 3)
    assert it.variables()["items"] == [0, 1, 2]


# -- R4: lexical events and spawns ---------------------------------------------------------


def test_R4_event_of_enclosing_machine_runs_in_the_enclosing_instance_scope(make):
    it = make("""
        (machine outer (var level := [5]) (event high [level > 3])
          (state s
            (machine inner (var level := [0])
              (state i1) (state i2)
              (on high i1 -> i2))
            (onentry (spawn inner i1))))
        (spawn outer s)""")
    it.step()
    assert it.active_states() == ["outer/s", "outer/s/inner/i2"]


def test_R4_enclosing_event_is_evaluated_once_per_step_per_enclosing_instance(make):
    calls: list[int] = []

    def poll() -> bool:
        calls.append(1)
        return False

    it = make("""
        (machine outer (event e [poll()])
          (state s
            (machine inner (state i) (state j) (on e i -> j) (on e i -> j again))
            (onentry (spawn inner i)))
          (state t)
          (on e s -> t))
        (spawn outer s)""", poll=poll)
    steps(it, 3)
    assert len(calls) == 3


def test_R4_own_event_shadows_an_enclosing_event_of_the_same_name(make):
    it = make("""
        (machine outer (event e [False])
          (state s
            (machine inner (event e [True]) (state i) (state j) (on e i -> j))
            (onentry (spawn inner i))))
        (spawn outer s)""")
    it.step()
    assert it.active_states() == ["outer/s", "outer/s/inner/j"]


def test_R4_events_and_variables_live_in_separate_namespaces(make):
    it = make("(machine m (var go := [True]) (event go [go]) (state a) (state b) (on go a -> b))"
              " (spawn m a)")
    it.step()
    assert it.active_states() == ["m/b"]
    assert it.variables("m") == {"go": True}


def test_R4_spawn_may_name_a_nested_an_enclosing_states_or_a_top_level_machine(make):
    it = make("""
        (machine root
          (state s
            (machine sibling (state x))
            (machine child
              (state c (onentry (spawn sibling x)) (onentry (spawn top t))))
            (onentry (spawn child c))))
        (machine top (state t))
        (spawn root s)""")
    assert it.active_states() == [
        "root/s", "root/s/child/c", "root/s/child/c/sibling/x", "root/s/child/c/top/t",
    ]
    assert it.notifications == []


def test_R4_a_spawn_prefers_the_innermost_machine_of_that_name(make):
    it = make("""
        (machine root
          (state s
            (machine worker (state nested))
            (machine mid
              (state x (machine worker (state innermost)) (onentry (spawn worker innermost))))
            (onentry (spawn worker nested)) (onentry (spawn mid x))))
        (machine worker (state nested) (state innermost))
        (spawn root s)""")
    assert it.active_states() == [
        "root/s", "root/s/worker/nested", "root/s/mid/x", "root/s/mid/x/worker/innermost",
    ]
    machines = [i.machine.path for i in it.instances()]
    assert machines == ["root", "root/s/worker", "root/s/mid", "root/s/mid/x/worker"]


def test_R4_machine_nested_in_another_state_is_not_in_scope(make):
    it = make("""
        (machine root
          (state a (machine hidden (state h)))
          (state b (onentry (spawn hidden h))))
        (spawn root b)""")
    assert it.active_states() == ["root/b"]
    assert "unknown machine 'hidden'" in only(it, Kind.MISSING_MACHINE).message
    assert kinds(it) == [Kind.MISSING_MACHINE]


def test_R3_writes_through_globals_and_nested_global_statements(make):
    it = make(
        "(var g := [0]) (var h := [0]) (var k := [0])"
        "(machine m (state a (running [\n"
        "globals()['g'] = g + 1; exec('h = h + 2')\n"
        "def bump():\n"
        "    global k\n"
        "    k = k + 3\n"
        "bump()])))"
        "(spawn m a)"
    )
    it.step()
    assert it.variables() == {"g": 1, "h": 2, "k": 3}


def test_R3_a_block_only_writes_back_the_names_it_assigns(make):
    holder: dict[str, object] = {}

    def poke() -> None:  # a host callback that sets a variable from outside, mid-block
        interpreter = holder["it"]
        assert hasattr(interpreter, "set_variable")
        interpreter.set_variable("speed", 7)  # type: ignore[attr-defined]

    it = make("(var speed := [1]) (var seen := [0])"
              "(machine m (state a (running [poke(); seen = speed]))) (spawn m a)", poke=poke)
    holder["it"] = it
    it.step()
    # speed is not written back over the host's 7; and reads are live, so seen is 7 too
    assert it.variables() == {"speed": 7, "seen": 7}


def test_R3_a_lambda_kept_in_a_variable_reads_current_values_when_called_later(make):
    it = make("(var x := [1]) (var f := [lambda: x * 10])"
              "(machine m (var n := [0]) (var g := [lambda: n + x])"
              " (state a (running [x = x + 1; n = n + 5; seen.append((f(), g()))])))"
              " (spawn m a)", seen=(seen := []))
    it.step()
    it.step()
    assert seen == [(20, 7), (30, 13)]
    it.set_variable("x", 100)
    assert it.variables()["f"]() == 1000
    assert it.variables("m")["g"]() == 110
