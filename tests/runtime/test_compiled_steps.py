"""Compiled steps (runtime/compiled.py): each state's share of a step is generated Python,
made once per state plan and program version; it must follow every live update, rename and
restart, and keep the rules of the general code (reports, positions, variables read at the
moment of use)."""

from __future__ import annotations

from typing import Any

import pytest

import lrp
from lrp import NotificationKind as Kind
from lrp.runtime import compiled

from .helpers import kinds, only, steps

# each test twice: with the steps compiled, and interpreted (conftest.py)
pytestmark = pytest.mark.usefixtures("tier")

FOLLOWER = """
(var limit := [10])
(machine m
  (var seen := [0])
  (state low (running [log.append(('low', seen))]))
  (state high (running [log.append(('high', seen))]))
  (event up [sensor() > limit])
  (on up low -> high t-up))
(spawn m low)
"""


def test_an_event_edited_by_an_update_is_seen_at_the_next_step(make):
    log: list[Any] = []
    it = make(FOLLOWER, log=log, sensor=lambda: 5)
    steps(it, 2)
    assert it.active_states() == ["m/low"]
    assert it.update(FOLLOWER.replace("sensor() > limit", "sensor() < limit")).applied
    it.step()
    assert it.active_states() == ["m/high"]


def test_a_running_block_edited_by_an_update_is_run_at_the_next_step(make):
    log: list[Any] = []
    it = make(FOLLOWER, log=log, sensor=lambda: 5)
    it.step()
    it.update(FOLLOWER.replace("log.append(('low', seen))", "log.append(('edited', seen))"))
    it.step()
    assert log == [("low", 0), ("edited", 0)]


def test_an_update_that_only_moves_lines_keeps_running_and_reporting_at_the_new_lines(make):
    it = make(FOLLOWER.replace("sensor() > limit", "sensor() > limit + 1/0"), log=[],
              sensor=lambda: 5)
    it.step()
    assert only(it, Kind.EXCEPTION).line == 7
    moved = "\n\n" + FOLLOWER.replace("sensor() > limit", "sensor() > limit + 1/0")
    assert it.update(moved).applied
    it.step()
    assert [n.line for n in it.notifications if n.kind == Kind.EXCEPTION] == [7, 9]


def test_a_renamed_state_keeps_its_compiled_step_correct(make):
    log: list[Any] = []
    it = make(FOLLOWER, log=log, sensor=lambda: 5)
    it.step()
    renamed = FOLLOWER.replace("state low", "state calm").replace("up low ->", "up calm ->") \
        .replace("(spawn m low)", "(spawn m calm)")
    result = it.update(renamed)
    assert result.applied and not result.restarted
    it.step()
    assert it.active_states() == ["m/calm"] and log == [("low", 0), ("low", 0)]
    it.update(renamed.replace("sensor() > limit", "sensor() < limit"))
    it.step()
    assert it.active_states() == ["m/high"]


def test_a_renamed_variable_is_read_under_its_new_name_by_compiled_blocks(make):
    log: list[Any] = []
    it = make(FOLLOWER, log=log, sensor=lambda: 5)
    it.step()
    it.set_variable("seen", 3, instance="m")
    result = it.update(FOLLOWER.replace("seen", "count"))
    assert result.applied and not result.restarted
    it.step()
    assert log[-1] == ("low", 3)


def test_a_global_added_by_an_update_is_read_by_a_compiled_event(make):
    it = make(FOLLOWER, log=[], sensor=lambda: 5)
    it.step()
    edited = FOLLOWER.replace("(var limit := [10])", "(var limit := [10]) (var low := [1])") \
        .replace("sensor() > limit", "sensor() > low")
    assert it.update(edited).applied
    it.step()
    assert it.active_states() == ["m/high"]


def test_a_restart_runs_the_compiled_steps_on_fresh_variables(make):
    log: list[Any] = []
    it = make(FOLLOWER, log=log, sensor=lambda: 5)
    it.set_variable("seen", 9, instance="m")
    it.step()
    it.restart()
    it.step()
    assert log == [("low", 9), ("low", 0)]


TWO_HOSTS = """
(machine worker
  (var name := [label])
  (state s (running [log.append(name)])))
(machine a (var label := ['a']) (state s (onentry (spawn worker s))))
(machine b (var label := ['b']) (state s (onentry (spawn worker s))))
(spawn a s)
(spawn b s)
"""


def test_instances_of_one_machine_each_read_their_own_variables(make):
    log: list[Any] = []
    it = make(TWO_HOSTS, log=log, label="host")
    steps(it, 2)
    assert log == ["host", "host", "host", "host"]
    it.set_variable("name", "first", instance="a/s/worker")
    it.set_variable("name", "second", instance="b/s/worker")
    it.step()
    assert log[-2:] == ["first", "second"]


def test_a_host_callback_setting_a_variable_reaches_only_the_instance_running_now(make):
    source = """
(machine worker
  (var n := [0])
  (state s (running [log.append((n, poke(), n))])))
(machine a (state s (onentry (spawn worker s))))
(machine b (state s (onentry (spawn worker s))))
(spawn a s)
(spawn b s)
"""
    log: list[Any] = []
    holder: dict[str, lrp.Interpreter] = {}

    def poke() -> None:
        holder["it"].set_variable("n", 7, instance="a/s/worker")

    it = make(source, log=log, poke=poke)
    holder["it"] = it
    it.step()
    assert log == [(0, None, 7), (0, None, 0)]


def test_an_ontime_variable_that_stops_being_a_number_is_reported_then_fires_again(make, clock):
    it = make("(machine m (var wait := [100]) (state a) (state b) (ontime wait a -> b))"
              " (spawn m a)")
    it.step()
    it.set_variable("wait", "later", instance="m")
    clock.advance(200)
    it.step()
    assert it.active_states() == ["m/a"] and kinds(it) == [Kind.BAD_TIMEOUT]
    it.set_variable("wait", 150, instance="m")
    it.step()
    assert it.active_states() == ["m/b"]


def test_a_compiled_event_that_is_not_a_boolean_is_reported_once_and_does_not_fire(make):
    it = make("(machine m (state a) (state b) (event e [value]) (on e a -> b)) (spawn m a)",
              value=1)
    steps(it, 3)
    assert it.active_states() == ["m/a"] and kinds(it) == [Kind.NOT_BOOLEAN]


def test_a_failing_compiled_block_is_reported_at_its_column_and_cleared_by_a_success(make):
    values = iter([0, 0, 1, 0])
    it = make("(machine m (state a (running [  log.append(1 / next(values))])))"
              " (spawn m a)", log=[], values=values)
    steps(it, 2)
    failure = only(it, Kind.EXCEPTION)
    assert (failure.line, failure.column) == (1, 44)  # the division
    steps(it, 2)  # a success in between: the failure is reported again
    assert kinds(it) == [Kind.EXCEPTION, Kind.EXCEPTION]


AFTER_A_FAILURE = """
(machine m
  (state a
    (running [log.append(1 / fail[0])])
    (machine c (state x (running [log.append('x')])))
    (onentry (spawn c x)))
  (state b)
  (event bad [1 / fail[0] < 0])
  (event no [log.append('no') or False])
  (event go [go[0]])
  (on bad a -> b) (on no a -> b) (on go a -> b t-go))
(spawn m a)
"""


def test_after_a_failing_block_the_rest_of_the_step_runs_and_reports_as_before(make):
    """A compiled step hands what follows a failing block to the general code
    (`StepCompiler.resume`): the checks after it, the running block, the children run
    as they did, their failures reported at the same lines and columns."""
    log: list[Any] = []
    fail, go = [0], [False]
    it = make(AFTER_A_FAILURE, log=log, fail=fail, go=go)
    records: list[Any] = []
    it.subscribe(records.append)
    steps(it, 3)  # `bad` fails, `no` and `go` are false, the running block fails, `x` runs
    assert log == ["no", "x"] * 3
    failures = [(Kind.EXCEPTION, 8, 15), (Kind.EXCEPTION, 4, 26)]  # each reported once
    assert [(n.kind, n.line, n.column) for n in it.notifications] == failures
    fail[0] = 1  # both succeed, which clears their failures
    it.step()
    assert log[-3:] == ["no", 1.0, "x"] and len(it.notifications) == 2
    fail[0], go[0] = 0, True  # `bad` fails again (reported again), then `go` fires
    it.step()
    assert log[-1] == "no" and it.active_states() == ["m/b"]
    assert [(n.kind, n.line, n.column) for n in it.notifications] == [
        *failures, (Kind.EXCEPTION, 8, 15)]
    assert [r.name for r in records if r.kind == "transition"] == ["t-go"]


RENAMED = """
(machine m
  (var n := [1])
  (state a (running [log.append(n)]))
  (state b (running [seen.add(n)]))
  (state c (running [log.apend(n)]))
  (event go [go[0]])
  (on go a -> b) (on go b -> c) (on go c -> a))
(spawn m a)
"""


def test_states_whose_blocks_differ_only_in_names_run_and_report_with_their_own(make):
    """States whose blocks differ only in the names they use share one compiled text
    (`StepCompiler._tree`): each still calls its own names, and a failure names what it
    named, at its line and column."""
    log: list[int] = []
    seen: set[int] = set()
    go = [False]
    it = make(RENAMED, log=log, seen=seen, go=go)
    for state in ("a", "b", "c"):
        assert it.active_states() == [f"m/{state}"]
        it.step()  # runs the state's block
        go[0] = True
        it.step()  # leaves it
        go[0] = False
    assert log == [1] and seen == {1}
    failure = only(it, Kind.EXCEPTION)
    assert (failure.line, failure.column) == (6, 22)
    assert "'list' object has no attribute 'apend'" in failure.message
    assert it.active_states() == ["m/a"]


@pytest.mark.parametrize("tier", ["compiled"], indirect=True)  # about compiled code
def test_states_whose_blocks_differ_only_in_names_compile_one_text(make):
    it = make(RENAMED.replace("log.apend(n)", "log.extend([n])"), log=[], seen=set(),
              go=[True])
    steps(it, 4)  # a, b, c, a: each compiled at its first step
    assert len(it._steps._codes) == 3  # type: ignore[attr-defined]
    assert len(it._steps._templates) == 2  # type: ignore[attr-defined]  # c's differs


def test_slow_compiled_blocks_are_warned_of_in_order_before_what_follows(make):
    """A compiled step asks whether its blocks were slow once, before anything else can
    run: each slow block is still warned of, in order, ahead of a later block's failure
    and of the transition an event fires."""
    from .test_errors import slow

    it = slow("""
(machine m
  (state a (running [work(100)]))
  (state b)
  (event one [work(10) or False])
  (event two [work(700) or False])
  (event three [work(5) or 1 / 0])
  (event four [work(600) or True])
  (on one a -> b) (on two a -> b) (on three a -> b) (on four a -> b t-four))
(spawn m a)
""")
    records: list[Any] = []
    it.subscribe(records.append)
    it.step()
    seen = [(r.kind, getattr(r, "message", "") or getattr(r, "name", "")) for r in records
            if r.kind in (Kind.SLOW_BLOCK, Kind.EXCEPTION, "transition")]
    assert seen == [
        (Kind.SLOW_BLOCK, "slow block: event 'two' took 700 ms (budget 500 ms)"),
        (Kind.EXCEPTION, "ZeroDivisionError: division by zero (in event 'three')"),
        (Kind.SLOW_BLOCK, "slow block: event 'four' took 600 ms (budget 500 ms)"),
        ("transition", "t-four"),
    ]
    assert it.active_states() == ["m/b"]


def test_a_fast_block_after_a_slow_one_is_not_warned_of(make):
    from .test_errors import slow

    it = slow("(machine m (state a (running [work(450)])) (event e [work(450) or False])"
              " (on e a -> a)) (spawn m a)")
    steps(it, 3)
    assert kinds(it) == []  # 900 ms in the step, no block over the budget


@pytest.mark.parametrize("tier", ["compiled"], indirect=True)  # about compiled code
def test_an_update_that_only_moves_lines_compiles_no_step_again(make):
    it = make(FOLLOWER, log=[], sensor=lambda: 5)
    steps(it, 2)
    compiled = dict(it._steps._codes)  # type: ignore[attr-defined]
    assert compiled
    for lines in range(1, 4):
        assert it.update("\n" * lines + FOLLOWER).applied
        it.step()
    assert it._steps._codes == compiled  # type: ignore[attr-defined]


# -- the tier: a state's first `COLD_STEPS` runs are interpreted, then it is compiled --------

@pytest.mark.parametrize("tier", ["default"])  # not the fixture's: the tier as it ships
def test_a_state_run_once_is_not_compiled_and_a_hot_one_is(make, tier):
    source = """
(machine m
  (state once)
  (state hot (running [log.append('hot')]))
  (eps once -> hot))
(spawn m once)
"""
    assert compiled.COLD_STEPS > 0
    log: list[Any] = []
    it = make(source, log=log)
    made: list[str] = []
    compile_step = it._steps._compile  # type: ignore[attr-defined]

    def spy(plan: Any, instance: Any) -> Any:
        made.append(plan.state.name)
        return compile_step(plan, instance)

    it._steps._compile = spy  # type: ignore[attr-defined]
    steps(it, compiled.COLD_STEPS + 1)
    assert made == []  # `once`'s step ran once, `hot`'s COLD_STEPS times: interpreted
    it.step()
    assert made == ["hot"]
    steps(it, 5)
    assert made == ["hot"] and log == ["hot"] * (compiled.COLD_STEPS + 6)
    assert it.notifications == []


TIERED = """
(machine m
  (var n := [0])
  (state a
    (running [log.append(n)])
    (onexit [n = n + 1]))
  (event bad [1 / (values.pop(0) - 1) < 0])
  (event odd [values.pop(0) == 1 and 'yes'])
  (event slow [work(values.pop(0)) or False])
  (event go [values.pop(0) == 1])
  (on bad a -> a)
  (on slow a -> a)
  (on odd a -> a)
  (on go a -> a t-go))
(spawn m a)
"""


@pytest.mark.parametrize("tier", ["default"])  # not the fixture's: the tier as it ships
def test_a_state_behaves_the_same_before_and_after_it_is_compiled(tier):
    """The same run, its state compiled at its first step, at its `COLD_STEPS + 1`-th (the
    tier as it ships), never: the same records, failures at the same line and column,
    slow-block warnings in the same order, the same transitions."""
    from .test_errors import slow

    def run(cold: int) -> list[tuple[Any, ...]]:
        saved = compiled.COLD_STEPS
        compiled.COLD_STEPS = cold
        try:
            it = slow(TIERED)
            values: list[int] = []
            log: list[int] = []
            it._evaluator.base.update(values=values, log=log)  # type: ignore[attr-defined]
            it.restart()
            seen: list[tuple[Any, ...]] = []
            it.subscribe(lambda record: seen.append(
                (record.kind, getattr(record, "name", None), getattr(record, "message", None),
                 getattr(record, "line", None), getattr(record, "column", None))))
            for number in range(2 * saved + 4):
                # by turns: `bad` fails; all are false; `slow` overruns and `odd` is not
                # a boolean; `go` fires; else each is false
                turn = number % 4
                values[:] = [1 if turn == 0 else 2, 700 if turn == 2 else 0,
                             1 if turn == 2 else 0, 1 if turn == 3 else 0]
                it.step()
                assert values == []  # each event ran once
            return [*seen, ("log", tuple(log))]
        finally:
            compiled.COLD_STEPS = saved

    tiered = run(compiled.COLD_STEPS)
    assert tiered == run(0) == run(10**9)
    kinds_seen = {entry[0] for entry in tiered}
    assert {Kind.EXCEPTION, Kind.NOT_BOOLEAN, Kind.SLOW_BLOCK, "transition"} <= kinds_seen


@pytest.mark.parametrize("error", [KeyboardInterrupt, SystemExit])
def test_keyboard_interrupt_in_a_reading_block_stops_the_step_with_its_window_closed(
        make, error):
    armed = [False]

    def poke() -> bool:
        if armed[0]:
            raise error()
        return False

    it = make("(machine m (state a (running [log.append(poke())])) (state b) (event e [poke()])"
              " (on e a -> b)) (spawn m a)", log=[], poke=poke)
    it.step()
    for event in (True, False):  # in the event, then in the running block
        armed[0] = True
        if not event:
            it.update("(machine m (state a (running [log.append(poke())])) (state b)) (spawn m a)")
        with pytest.raises(error) as caught:
            it.step()
        assert caught.traceback[-1].name == "poke"
        assert it._evaluator.guard.window is None  # type: ignore[attr-defined]
        armed[0] = False
        it.step()  # the interpreter is still usable
        assert it.notifications == [] and it.active_states() == ["m/a"]
