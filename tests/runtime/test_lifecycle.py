"""Lifecycle and one interpretation step, rules R5-R8."""

from __future__ import annotations

import pytest

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, only, steps

# -- R5: start -----------------------------------------------------------------------------


def test_R5_construction_starts_the_program_so_active_states_are_known_at_once(make):
    it = make("(machine m (state a) (state b)) (spawn m b)")
    assert it.active_states() == ["m/b"]


def test_R5_globals_are_initialised_before_the_top_level_spawns_run(make):
    log: list[str] = []
    it = make("""
        (var g := [log.append("global") or 7])
        (machine m (var v := [g * 2]) (state s (onentry [log.append("enter s")])))
        (spawn m s)""", log=log)
    assert log == ["global", "enter s"]
    assert it.variables("m") == {"v": 14}


def test_R5_several_top_level_spawns_are_concurrent_roots_started_in_order(make):
    log: list[str] = []
    it = make("""
        (machine b (state s (onentry [log.append("b")]) (running [log.append("run b")])))
        (machine a (state s (onentry [log.append("a")]) (running [log.append("run a")])))
        (spawn b s) (spawn a s)""", log=log)
    it.step()
    assert it.active_states() == ["b/s", "a/s"]
    assert log == ["b", "a", "run b", "run a"]


def test_R5_a_second_top_level_spawn_of_the_same_machine_is_ignored_with_a_notification(make):
    log: list[str] = []
    source = ("(machine m (state a (onentry [log.append('a')]))"
              " (state b (onentry [log.append('b')]))) (spawn m a) (spawn m b)")
    it = make(source, log=log)
    assert it.active_states() == ["m/a"]
    assert log == ["a"]
    notification = only(it, Kind.DUPLICATE_SPAWN)
    assert "'m' is already spawned" in notification.message
    assert (notification.line, notification.column) == (1, source.index("(spawn m b)") + 1)


def test_R5_a_program_that_does_not_parse_raises_from_the_constructor(make):
    with pytest.raises(lrp.LRPSyntaxError):
        make("(machine m (state a)")


# -- R6: entering a state ------------------------------------------------------------------


def test_R6_onentry_items_run_in_textual_order_blocks_and_spawns_alike(make):
    log: list[str] = []
    make("""
        (machine m
          (state s
            (onentry [log.append("first")])
            (onentry (spawn child c))
            (onentry [log.append("last")])))
        (machine child (var v := [log.append("child var")])
          (state c (onentry [log.append("child")])))
        (spawn m s)""", log=log)
    assert log == ["first", "child var", "child", "last"]


def test_R6_the_state_timer_starts_before_its_onentry_runs(make):
    it = make("(machine m (state a (onentry [lrp.sleep(0.3)])) (state b) (ontime 300 a -> b))"
              " (spawn m a)")
    assert it.time() == 300.0
    it.step()
    assert it.active_states() == ["m/b"]


def test_R6_state_is_active_while_its_onentry_runs(make):
    seen: list[list[str]] = []
    holder: list[lrp.Interpreter] = []
    it = make("(machine m (state a) (state b (onentry [seen.append(active())])) "
              "(eps a -> b)) (spawn m a)", seen=seen, active=lambda: holder[0].active_states())
    holder.append(it)
    it.step()
    assert seen == [["m/b"]]


def test_R6_spawn_creates_a_child_owned_by_the_state_instance_in_its_start_state(make):
    it = make("""
        (machine m (state s (machine inner (state x) (state y)) (onentry (spawn inner y))))
        (spawn m s)""")
    assert it.active_states() == ["m/s", "m/s/inner/y"]
    assert [i.path for i in it.instance("m").children] == ["m/s/inner"]


def test_R6_spawning_a_machine_already_running_in_the_state_instance_is_ignored(make):
    log: list[str] = []
    it = make("""
        (machine m (state s (onentry (spawn inner x)) (onentry (spawn inner y))
          (machine inner (state x (onentry [log.append("x")]))
                         (state y (onentry [log.append("y")])))))
        (spawn m s)""", log=log)
    assert it.active_states() == ["m/s", "m/s/inner/x"]
    assert log == ["x"]
    assert "'inner' already runs in state 's'" in only(it, Kind.DUPLICATE_SPAWN).message


def test_R6_a_machine_spawning_itself_is_refused_instead_of_recursing_forever(make):
    it = make("(machine m (state a (onentry (spawn m a)))) (spawn m a)")
    assert it.active_states() == ["m/a"]
    assert "would spawn itself forever" in only(it, Kind.RECURSIVE_SPAWN).message
    it.step()


def test_R6_a_spawn_cycle_through_other_start_states_is_refused_too(make):
    it = make("(machine m (state a (onentry (spawn m b))) (state b (onentry (spawn m a))))"
              " (spawn m a)")
    assert it.active_states() == ["m/a", "m/a/m/b"]
    assert kinds(it) == [Kind.RECURSIVE_SPAWN]


def test_R6_nesting_that_grows_step_by_step_stops_at_a_depth_limit(make):
    # Each step, the innermost instance re-enters a, which spawns one more level.
    it = make("(machine m (state a (onentry (spawn m b))) (state b) (eps b -> a)) (spawn m a)")
    steps(it, 100)
    depth = len(it.instances())
    assert depth == 64
    assert "nest at most 64 deep" in only(it, Kind.RECURSIVE_SPAWN).message
    it.step()
    assert len(it.instances()) == depth


# -- R7: exiting a state -------------------------------------------------------------------


def test_R7_children_are_stopped_deepest_first_then_the_state_onexit_runs(make):
    log: list[str] = []
    it = make("""
        (var go := [False])
        (machine m
          (state s (onexit [log.append("exit m/s")])
            (machine mid
              (state ms (onexit [log.append("exit mid")])
                (machine leaf (state ls (onexit [log.append("exit leaf")])))
                (onentry (spawn leaf ls))))
            (onentry (spawn mid ms)))
          (state t)
          (on [go] s -> t))
        (spawn m s)""", log=log)
    assert it.active_states() == ["m/s", "m/s/mid/ms", "m/s/mid/ms/leaf/ls"]
    it.set_variable("go", True)
    it.step()
    assert log == ["exit leaf", "exit mid", "exit m/s"]
    assert it.active_states() == ["m/t"]


def test_R7_child_machines_are_stopped_in_reverse_spawn_order(make):
    log: list[str] = []
    it = make("""
        (machine m
          (state s
            (machine one (state x (onexit [log.append("one")])))
            (machine two (state x (onexit [log.append("two")])))
            (machine three (state x (onexit [log.append("three")])))
            (onentry (spawn one x)) (onentry (spawn two x)) (onentry (spawn three x)))
          (state t) (eps s -> t))
        (spawn m s)""", log=log)
    it.step()
    assert log == ["three", "two", "one"]


def test_R7_stop_and_exit_records_follow_the_same_order(make):
    records: list[lrp.Record] = []
    it = make("""
        (machine m (state s (machine c (state x)) (onentry (spawn c x))) (state t) (eps s -> t))
        (spawn m s)""")
    it.subscribe(lambda record: records.append(record))
    it.step()
    shown = [(r.kind, r.path, r.state or r.name) for r in records]
    assert shown == [
        ("exit", "m/s/c", "x"), ("stop", "m/s/c", None), ("exit", "m", "s"),
        ("transition", "m", "s->t"), ("enter", "m", "t"),
    ]


# -- R8: one step --------------------------------------------------------------------------


def test_R8_root_instances_are_processed_in_spawn_order(make):
    log: list[str] = []
    it = make("""
        (machine z (state s (running [log.append("z")])))
        (machine y (state s (running [log.append("y")])))
        (spawn z s) (spawn y s)""", log=log)
    steps(it, 2)
    assert log == ["z", "y", "z", "y"]


def test_R8_the_first_transition_in_lexical_order_fires_wildcards_included(make):
    wildcard_first = make("(machine m (state a) (state b) (state w) "
                          "(on [True] *-> w) (on [True] a -> b)) (spawn m a)")
    wildcard_first.step()
    assert wildcard_first.active_states() == ["m/w"]
    normal_first = make("(machine m (state a) (state b) (state w) "
                        "(on [True] a -> b) (on [True] *-> w)) (spawn m a)")
    normal_first.step()
    assert normal_first.active_states() == ["m/b"]


def test_R8_only_transitions_from_the_active_state_are_inspected(make):
    it = make("(machine m (state a) (state b) (state c) (eps b -> c) (on [False] a -> b))"
              " (spawn m a)")
    steps(it, 3)
    assert it.active_states() == ["m/a"]


def test_R8_at_most_one_transition_fires_per_instance_per_step(make):
    it = make("(machine m (state a) (state b) (state c) (eps a -> b) (eps b -> c)) (spawn m a)")
    record = it.step()
    assert [r.name for r in record.fired] == ["a->b"]
    assert it.active_states() == ["m/b"]
    it.step()
    assert it.active_states() == ["m/c"]


def test_R8_when_a_transition_fires_running_and_children_do_not_run(make):
    log: list[str] = []
    it = make("""
        (machine m
          (state a (running [log.append("running a")])
            (machine c (state x (running [log.append("child")])))
            (onentry (spawn c x)))
          (state b)
          (eps a -> b))
        (spawn m a)""", log=log)
    it.step()
    assert log == []
    assert it.active_states() == ["m/b"]


def test_R8_outer_machines_have_priority_over_nested_ones(make):
    polled: list[str] = []
    it = make("""
        (machine m
          (state a
            (machine c (state x) (state y) (on [polled.append("inner") or True] x -> y))
            (onentry (spawn c x)))
          (state b)
          (on [True] a -> b))
        (spawn m a)""", polled=polled)
    it.step()
    assert it.active_states() == ["m/b"]
    assert polled == []


def test_R8_without_a_transition_running_runs_then_children_in_spawn_order(make):
    log: list[str] = []
    it = make("""
        (machine m
          (state a (running [log.append("a")])
            (machine c1 (state x (running [log.append("c1")])))
            (machine c2 (state x (running [log.append("c2")])))
            (onentry (spawn c2 x)) (onentry (spawn c1 x))))
        (spawn m a)""", log=log)
    it.step()
    assert log == ["a", "c2", "c1"]


def test_R8_a_nested_machine_may_fire_in_the_same_step_as_its_parent_runs(make):
    it = make("""
        (machine m
          (state a (machine c (state x) (state y) (eps x -> y)) (onentry (spawn c x))))
        (spawn m a)""")
    it.step()
    assert it.active_states() == ["m/a", "m/a/c/y"]


def test_R8_the_fired_transition_is_recorded_as_the_instances_last_transition(make):
    it = make("(machine m (state a) (state b) (eps a -> b go) (eps b -> a)) (spawn m a)")
    assert it.last_transition("m") is None
    it.step()
    assert it.last_transition("m") == "go"
    it.step()
    assert it.last_transition("m") == "b->a"


def test_R8_a_step_returns_what_happened_in_order(make):
    it = make("(machine m (state a (onexit [boom])) (state b) (eps a -> b go)) (spawn m a)")
    record = it.step()
    assert record.index == 1
    assert [(r.kind) for r in record.records] == ["unknown-name", "exit", "transition", "enter"]
    assert [r.name for r in record.fired] == ["go"]
