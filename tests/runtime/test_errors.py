"""Error tolerance, rules E1-E5: the interpreter never stops for a program error."""

from __future__ import annotations

import pytest

import lrp
from lrp import NotificationKind as Kind

from .helpers import kinds, only, steps

# each test twice: with the steps compiled, and interpreted (conftest.py)
pytestmark = pytest.mark.usefixtures("tier")

# -- E1: missing states, events and machines -----------------------------------------------


def test_E1_a_transition_to_a_missing_state_never_fires_and_its_trigger_is_not_evaluated(make):
    polled: list[int] = []
    source = "(machine m (state a) (on [polled.append(1) or True] a -> nowhere)) (spawn m a)"
    it = make(source, polled=polled)
    steps(it, 3)
    assert it.active_states() == ["m/a"]
    assert polled == []
    notification = only(it, Kind.MISSING_STATE)
    assert "unknown state 'nowhere'" in notification.message
    assert (notification.line, notification.column) == (1, source.index("nowhere") + 1)
    assert notification.path == "m"


def test_E1_a_transition_on_a_missing_event_never_fires(make):
    source = "(machine m (state a) (state b) (on ghost a -> b)) (spawn m a)"
    it = make(source)
    steps(it, 3)
    assert it.active_states() == ["m/a"]
    notification = only(it, Kind.MISSING_EVENT)
    assert "unknown event 'ghost'" in notification.message
    assert notification.column == source.index("ghost") + 1


def test_E1_a_spawn_of_a_missing_machine_does_nothing(make):
    it = make("(machine m (state a (onentry (spawn ghost x)))) (spawn m a) (spawn phantom s)")
    assert it.active_states() == ["m/a"]
    messages = [n.message for n in it.notifications]
    assert kinds(it) == [Kind.MISSING_MACHINE, Kind.MISSING_MACHINE]
    assert "unknown machine 'ghost'" in messages[0]
    assert "unknown machine 'phantom'" in messages[1]


def test_E1_a_spawn_in_a_missing_start_state_does_nothing(make):
    it = make("(machine m (state a (onentry (spawn c nope)) (machine c (state x)))) (spawn m a)"
              " (machine n (state s)) (spawn n typo)")
    assert it.active_states() == ["m/a"]
    assert [n.message for n in it.notifications] == [
        "spawn of machine 'c' in unknown start state 'nope'",
        "spawn of machine 'n' in unknown start state 'typo'",
    ]


# -- E2: failing blocks --------------------------------------------------------------------


def test_E2_a_block_using_an_unknown_name_is_abandoned_at_that_point(make):
    log: list[int] = []
    it = make("(machine m (state a (running [log.append(1); undefined_thing; log.append(2)])))"
              " (spawn m a)", log=log)
    it.step()
    assert log == [1]
    assert "undefined_thing" in only(it, Kind.UNKNOWN_NAME).message


def test_E2_assignments_made_before_the_failure_are_kept(make):
    it = make("(var x := [0]) (machine m (state a (running [x = 1; 1 / 0; x = 2])))"
              " (spawn m a)")
    it.step()
    assert it.variables() == {"x": 1}


def test_E2_a_state_whose_onentry_failed_is_still_entered_and_later_items_run(make):
    log: list[str] = []
    it = make("(machine m (state a) (state b (onentry [1 / 0]) (onentry [log.append('next')])"
              " (running [log.append('running')])) (eps a -> b)) (spawn m a)", log=log)
    steps(it, 2)
    assert it.active_states() == ["m/b"]
    assert log == ["next", "running"]


def test_E2_a_failing_onexit_still_exits(make):
    it = make("(machine m (state a (onexit [raise RuntimeError('no')])) (state b) (eps a -> b))"
              " (spawn m a)")
    it.step()
    assert it.active_states() == ["m/b"]
    assert only(it, Kind.EXCEPTION).message.startswith("RuntimeError: no")


def test_E2_a_failed_event_does_not_occur(make):
    it = make("(machine m (state a) (state b) (event e [{}['key']]) (on e a -> b)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/a"]
    assert only(it, Kind.EXCEPTION).message.startswith("KeyError: 'key'")


def test_E2_a_failed_var_initialiser_leaves_the_var_none(make):
    it = make("(var a := [int('x')]) (machine m (var b := [[][1]]) (state s)) (spawn m s)")
    assert it.variables() == {"a": None}
    assert it.variables("m") == {"b": None}
    assert kinds(it) == [Kind.EXCEPTION, Kind.EXCEPTION]


def test_E2_a_failing_running_block_does_not_stop_children_or_other_roots(make):
    log: list[str] = []
    it = make("""
        (machine m (state a (running [1 / 0])
          (machine c (state x (running [log.append("child")]))) (onentry (spawn c x))))
        (machine n (state s (running [log.append("other root")])))
        (spawn m a) (spawn n s)""", log=log)
    steps(it, 2)
    assert log == ["child", "other root", "child", "other root"]


@pytest.mark.parametrize("error", [KeyboardInterrupt, SystemExit])
def test_E2_keyboard_interrupt_and_system_exit_are_not_swallowed(make, error):
    armed = [False]

    def poke() -> None:
        if armed[0]:
            raise error()

    it = make("(var n := [0]) (machine m (state a (running [n = n + 1; poke()]))) (spawn m a)",
              poke=poke)
    it.step()
    armed[0] = True
    with pytest.raises(error):
        it.step()
    armed[0] = False
    it.step()  # the interpreter is still usable
    assert it.variables() == {"n": 3}
    assert it.notifications == []
    with pytest.raises(error):
        make("(var boom := [raise_it()])", raise_it=lambda: (_ for _ in ()).throw(error()))


def test_E2_exception_classes_with_broken_str_or_repr_never_escape(make):
    class Unprintable(Exception):
        def __str__(self) -> str:
            raise RuntimeError("cannot print")

    class NoRepr:
        def __repr__(self) -> str:
            raise RuntimeError("cannot repr")

    def fail() -> None:
        raise Unprintable()

    it = make("(var t := [odd]) (machine m (state a (running [fail()])) (state b) (state c)"
              " (on [odd] a -> b) (ontime t a -> c)) (spawn m a)", fail=fail, odd=NoRepr())
    it.step()
    assert set(kinds(it)) == {Kind.EXCEPTION, Kind.NOT_BOOLEAN, Kind.BAD_TIMEOUT}
    assert any(n.message.startswith("Unprintable: <exception text unavailable")
               for n in it.notifications)
    assert any("its repr() raised RuntimeError" in n.message for n in it.notifications)


# -- E3: values of the wrong type ----------------------------------------------------------


@pytest.mark.parametrize("value", ["1", "'yes'", "None", "[True]", "0.0"])
def test_E3_an_event_whose_value_is_not_a_boolean_does_not_occur(make, value):
    it = make(f"(machine m (state a) (state b) (event e [{value}]) (on e a -> b)) (spawn m a)")
    it.step()
    assert it.active_states() == ["m/a"]
    notification = only(it, Kind.NOT_BOOLEAN)
    assert notification.message.startswith("event 'e' is not a boolean: it gave")


@pytest.mark.parametrize("value", ["True", "'500'", "-1", "None", "float('nan')", "b'5'", "1j"])
def test_E3_an_ontime_whose_value_is_not_a_non_negative_number_never_fires(make, clock, value):
    it = make(f"(var t := [{value}]) (machine m (state a) (state b) (ontime t a -> b))"
              " (spawn m a)")
    clock.advance(10_000)
    it.step()
    assert it.active_states() == ["m/a"]
    assert "needs a non-negative number of ms" in only(it, Kind.BAD_TIMEOUT).message


def test_E3_an_ontime_naming_no_variable_never_fires(make, clock):
    it = make("(machine m (state a) (state b) (ontime nothing a -> b)) (spawn m a)")
    clock.advance(10_000)
    it.step()
    assert it.active_states() == ["m/a"]
    assert "unknown variable 'nothing'" in only(it, Kind.MISSING_VARIABLE).message


# -- E4: notifications ---------------------------------------------------------------------


def test_E4_a_notification_carries_kind_message_path_position_and_time(make, clock):
    source = ("(machine m (state s (machine c (state x (running [1 / 0])))"
              " (onentry (spawn c x)))) (spawn m s)")
    it = make(source)
    clock.advance(42)
    it.step()
    notification = only(it, Kind.EXCEPTION)
    assert notification.message == "ZeroDivisionError: division by zero (in running of state 'x')"
    assert notification.path == "m/s/c"
    column = source.index("1 / 0") + 1
    assert (notification.line, notification.column) == (1, column)
    assert notification.time == 42.0
    assert notification.severity == "error"
    assert notification.render("robot.lrp") == (
        f"robot.lrp:1:{column}: error: ZeroDivisionError: division by zero (in running of "
        "state 'x') [instance m/s/c]"
    )


def test_E4_an_unknown_name_is_named_in_the_message(make):
    it = make("(machine m (state a (running [motors.forward(1)]))) (spawn m a)")
    it.step()
    assert "NameError: name 'motors' is not defined" in only(it, Kind.UNKNOWN_NAME).message


def test_E4_line_and_column_point_at_the_failing_line_inside_a_multi_line_block(make):
    source = """(machine m
  (state a
    (running [
      x = 1
      y = x + 1
      z = y / (x - 1)
      w = 2])))
(spawn m a)"""
    it = make(source)
    it.step()
    notification = only(it, Kind.EXCEPTION)
    assert notification.line == 6
    assert notification.column == source.splitlines()[5].index("y /") + 1


def test_E4_a_failure_inside_a_nested_function_points_at_its_line(make):
    source = """(machine m (state a (running [
        def helper():
            return missing_name
        helper()])))
(spawn m a)"""
    it = make(source)
    it.step()
    notification = only(it, Kind.UNKNOWN_NAME)
    assert (notification.line, notification.column) == (3, 20)


def test_E4_same_failure_reported_once_until_it_succeeds(make):
    it = make("(var d := [0]) (machine m (state a (running [1 / d]))) (spawn m a)")
    steps(it, 100)
    assert kinds(it) == [Kind.EXCEPTION]
    it.set_variable("d", 1)
    steps(it, 5)
    it.set_variable("d", 0)
    steps(it, 5)
    assert kinds(it) == [Kind.EXCEPTION, Kind.EXCEPTION]


def test_E4_same_element_reported_once_whichever_instance_hit_it(make):
    it = make("""
        (machine left (state s (onentry (spawn w a))))
        (machine right (state s (onentry (spawn w a))))
        (machine w (state a (running [1 / 0])))
        (spawn left s) (spawn right s)""")
    steps(it, 10)
    assert kinds(it) == [Kind.EXCEPTION]
    assert it.notifications[0].path == "left/s/w"


def test_E4_one_failing_instance_beside_a_healthy_one_does_not_flood(make):
    it = make("""
        (machine left (state s (onentry (spawn w a))))
        (machine right (state s (onentry (spawn w a))))
        (machine w (var d := [1]) (state a (running [1 / d])))
        (spawn left s) (spawn right s)""")
    it.set_variable("d", 0, instance="right/s/w")
    steps(it, 10)
    assert kinds(it) == [Kind.EXCEPTION]
    it.set_variable("d", 1, instance="right/s/w")
    it.step()  # every instance that failed has now succeeded: it may be reported again
    it.set_variable("d", 0, instance="left/s/w")
    steps(it, 3)
    assert [n.path for n in it.notifications] == ["right/s/w", "left/s/w"]


def test_E4_a_rejected_update_is_no_program_change(make):
    source = "(machine m (state a (running [1 / 0]))) (spawn m a)"
    it = make(source)
    it.step()
    assert not it.update(source + " (machine").applied
    steps(it, 3)
    assert kinds(it) == [Kind.EXCEPTION]


def test_E4_different_kinds_of_one_element_are_reported_separately(make):
    it = make("(var v := [1]) (machine m (state a) (state b) (event e [1 / v]) (on e a -> b))"
              " (spawn m a)")
    steps(it, 3)
    it.set_variable("v", 0)
    steps(it, 3)
    assert kinds(it) == [Kind.NOT_BOOLEAN, Kind.EXCEPTION]


def test_E4_the_notification_list_keeps_the_latest_thousand(make):
    source = " ".join(f"(var v{i} := [1 / 0])" for i in range(1100))
    it = make(source)
    assert len(it.notifications) == 1000
    assert it.notifications[-1].message.endswith("(in initialiser of var 'v1099')")


def test_E4_notifications_reach_subscribers_and_the_step_record(make):
    received: list[object] = []
    it = make("(machine m (state a (running [nope]))) (spawn m a)")
    it.subscribe(received.append)
    record = it.step()
    assert received == list(record.records) == it.notifications


# -- E5: slow blocks -----------------------------------------------------------------------


class FakeTimer:
    """A stopwatch (seconds) that moves only when a block does "work", or the clock sleeps."""

    def __init__(self) -> None:
        self.seconds = 0.0

    def __call__(self) -> float:
        return self.seconds

    def work(self, ms: float) -> None:
        self.seconds += ms / 1000.0


class SleepingClock(lrp.ManualClock):
    """A ManualClock whose sleep takes real time on the fake timer, like a real clock."""

    def __init__(self, timer: FakeTimer) -> None:
        super().__init__()
        self.timer = timer

    def sleep(self, ms: float) -> None:
        super().sleep(ms)
        self.timer.work(ms)


def slow(source: str, **options: object) -> lrp.Interpreter:
    timer = FakeTimer()
    return lrp.Interpreter(source, bindings={"work": timer.work}, clock=SleepingClock(timer),
                           timer=timer, **options)  # type: ignore[arg-type]


def test_E5_a_block_over_the_budget_gives_a_slow_block_warning(make):
    it = slow("(machine m (state a (running [work(600)]))) (spawn m a)")
    it.step()
    warning = only(it, Kind.SLOW_BLOCK)
    assert warning.severity == "warning"
    assert warning.message == "slow block: running of state 'a' took 600 ms (budget 500 ms)"
    quick = slow("(machine m (state a (running [work(499)]))) (spawn m a)")
    quick.step()
    assert quick.notifications == []


def test_E5_time_inside_lrp_sleep_does_not_count(make):
    it = slow("(machine m (state a (running [work(300); lrp.sleep(2); work(100)]))) (spawn m a)")
    it.step()
    assert it.notifications == []
    assert it.time() == 2000.0
    slower = slow("(machine m (state a (running [work(300); lrp.sleep(2); work(300)])))"
                  " (spawn m a)")
    slower.step()
    assert "took 600 ms" in only(slower, Kind.SLOW_BLOCK).message


def test_E5_the_budget_is_configurable(make):
    it = slow("(machine m (state a (running [work(150)]))) (spawn m a)", slow_block_ms=100)
    it.step()
    assert "(budget 100 ms)" in only(it, Kind.SLOW_BLOCK).message


def test_E5_a_slow_block_is_reported_once_even_though_it_succeeds(make):
    it = slow("(machine m (state a (running [work(600)]))) (spawn m a)")
    steps(it, 10)
    assert kinds(it) == [Kind.SLOW_BLOCK]
