"""The interpreter's lock (`lrp.runtime.steplock.StepLock`): reentrant, exclusive, and a
thread that waits for it is let in by the next release, even against a loop that steps as
fast as it can."""

from __future__ import annotations

import threading

import pytest

import lrp
from lrp.runtime.clock import ManualClock
from lrp.runtime.steplock import StepLock


def _in_thread(function):  # type: ignore[no-untyped-def]
    result: list[object] = []
    thread = threading.Thread(target=lambda: result.append(function()))
    thread.start()
    thread.join(10)
    assert not thread.is_alive()
    return result[0]


def test_reentrant_for_its_holder_and_exclusive_for_others() -> None:
    lock = StepLock()
    assert lock.acquire()
    assert lock.acquire()  # again, by its holder
    assert _in_thread(lambda: lock.acquire(blocking=False)) is False
    lock.release()
    assert _in_thread(lambda: lock.acquire(blocking=False)) is False  # still held once
    lock.release()
    assert lock.free == [True] and lock.owner == 0 and lock.depth == 0

    def take_and_give() -> bool:
        taken = lock.acquire(blocking=False)
        lock.release()
        return taken

    assert _in_thread(take_and_give) is True


def test_only_its_holder_releases_it() -> None:
    lock = StepLock()
    with pytest.raises(RuntimeError, match="un-acquired"):
        lock.release()
    with lock:
        def release() -> str:
            try:
                lock.release()
            except RuntimeError as error:
                return str(error)
            return "released"

        assert "un-acquired" in str(_in_thread(release))
    assert lock.free == [True]


def test_threads_that_wait_are_let_in_one_at_a_time() -> None:
    lock = StepLock()
    inside = 0
    most = 0
    total = 0

    def work() -> None:
        nonlocal inside, most, total
        for _ in range(300):
            with lock:
                inside += 1
                most = max(most, inside)
                seen = total
                threading.Event().wait(0)  # let another thread run, inside the lock
                total = seen + 1
                inside -= 1

    threads = [threading.Thread(target=work) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert not any(thread.is_alive() for thread in threads)
    assert (most, total) == (1, 1200)
    assert lock.free == [True] and lock.waiting == 0


def test_a_change_from_another_thread_gets_in_while_the_loop_steps_flat_out() -> None:
    # The loop steps until the other thread's change is applied (at most a bound far beyond
    # what a hand-over needs): the change must get the lock while the loop still runs.
    it = lrp.Interpreter("(var n := [0]) (machine m (state a (running [n = n + 0]))) (spawn m a)",
                         clock=ManualClock())
    stepping, done = threading.Event(), threading.Event()

    def change() -> None:
        stepping.wait(10)  # so that the changes come while the loop steps
        for value in range(1, 21):
            it.set_variable("n", value)
        done.set()

    other = threading.Thread(target=change)
    tick = it.tick
    other.start()
    steps = 0
    while steps < 2_000_000:
        tick()
        steps += 1
        stepping.set()
        if done.is_set():
            break
    else:
        pytest.fail("the changes never got the lock while the loop stepped")
    other.join(10)
    assert it.variables()["n"] == 20
    assert it._lock.free == [True] and it._lock.waiting == 0


def test_a_query_from_inside_a_step_reads_the_live_run() -> None:
    seen: list[list[str]] = []
    box: list[lrp.Interpreter] = []
    it = lrp.Interpreter("(machine m (state a (running [seen.append(box[0].active_states())]))) "
                         "(spawn m a)", bindings={"seen": seen, "box": box},
                         clock=ManualClock())
    box.append(it)
    it.tick()
    it.step()
    assert seen == [["m/a"], ["m/a"]]
    assert it._lock.free == [True] and it._lock.depth == 0


def test_a_step_inside_a_step_is_refused_and_the_lock_is_given_back() -> None:
    errors: list[str] = []
    box: list[lrp.Interpreter] = []

    def attempt() -> None:
        try:
            box[0].tick()
        except RuntimeError as error:
            errors.append(str(error))

    it = lrp.Interpreter("(machine m (state a (running [attempt()]))) (spawn m a)",
                         bindings={"attempt": attempt}, clock=ManualClock())
    box.append(it)
    it.step()
    assert errors and "cannot be called from inside a step" in errors[0]
    assert it._lock.free == [True] and it._lock.depth == 0 and it._lock.owner == 0

    def take_and_give() -> bool:
        taken = it._lock.acquire(blocking=False)
        it._lock.release()
        return taken

    assert _in_thread(take_and_give) is True


class _StruckList(list[bool]):
    """The lock's token list, with a signal's exception armed to strike just after the next
    pop that finds the token (as CPython delivers one at the end of the pop's call)."""

    armed = False

    def pop(self, *args: int) -> bool:  # type: ignore[override]
        token = super().pop(*args)
        if self.armed:
            self.armed = False
            raise KeyboardInterrupt("struck just after the pop")
        return token


@pytest.fixture
def struck(monkeypatch: pytest.MonkeyPatch) -> type[StepLock]:
    """Interpreters made now get a lock whose token list is a `_StruckList`."""
    import lrp.runtime.interpreter as interpreter_module

    class StruckLock(StepLock):
        __slots__ = ()

        def __init__(self) -> None:
            super().__init__()
            self.free = _StruckList([True])

    monkeypatch.setattr(interpreter_module, "StepLock", StruckLock)
    return StruckLock


def _is_free(lock: StepLock) -> bool:
    return list(lock.free) == [True] and lock.owner == 0 and lock.depth == 0


@pytest.mark.parametrize("way", ["tick", "step", "tick_until", "acquire", "with"])
def test_a_signal_just_after_the_pop_leaves_the_lock_free(struck: type[StepLock],
                                                         way: str) -> None:
    # Without giving the token back, the next acquire by any thread waits for ever: a
    # `lrp run --speed max` stopped by Ctrl-C or SIGTERM at that moment hung in its
    # shutdown.
    it = lrp.Interpreter("(var n := [0]) (machine m (state a (running [n = n + 1]))) "
                         "(spawn m a)", clock=ManualClock())
    it.tick()
    lock = it._lock
    assert isinstance(lock.free, _StruckList)
    lock.free.armed = True
    with pytest.raises(KeyboardInterrupt, match="just after the pop"):
        if way == "tick":
            it.tick()
        elif way == "step":
            it.step()
        elif way == "tick_until":
            it.tick_until([], lambda _ms: None, 10.0)
        elif way == "acquire":
            lock.acquire()
        else:
            with lock:
                pytest.fail("the lock was entered")
    assert _is_free(lock)
    assert it.variables()["n"] == 1  # no step was taken

    def take_and_give() -> bool:
        taken = lock.acquire(blocking=False)
        lock.release()
        return taken

    assert _in_thread(take_and_give) is True
    it.tick()
    assert it.variables()["n"] == 2


def test_a_signal_in_a_hand_over_still_lets_the_waiting_thread_in(
        struck: type[StepLock]) -> None:
    lock = struck()
    assert isinstance(lock.free, _StruckList)
    lock.acquire()
    entered = threading.Event()

    def wait_then_enter() -> None:
        with lock:
            entered.set()

    other = threading.Thread(target=wait_then_enter)
    other.start()
    while not lock.waiting:
        threading.Event().wait(0.001)
    # The release hands the token to the waiting thread: the pop that takes it for that
    # thread is struck, in the releasing one.
    lock.free.armed = True
    with pytest.raises(KeyboardInterrupt):
        lock.release()
    other.join(10)
    assert not other.is_alive() and entered.is_set()
    assert _is_free(lock) and lock.waiting == 0


# The free loop (`tick_until`) keeps the lock from one step to the next, `after_step`
# included, while no other thread waits for it.

COUNTER = "(var n := [0]) (machine m (state a (running [n = n + 1]))) (spawn m a)"


def test_changes_from_other_threads_get_in_while_the_free_loop_steps_flat_out() -> None:
    it = lrp.Interpreter(COUNTER, clock=ManualClock())
    stepping, done = threading.Event(), threading.Event()

    def change() -> None:
        stepping.wait(10)  # so that the changes come while the loop steps
        for value in range(1, 21):
            it.set_variable("n", -value)
        done.set()

    other = threading.Thread(target=change)
    other.start()
    commands: list[str] = []

    def after_step(_ms: float) -> None:
        stepping.set()
        if done.is_set() or it.step_count >= 2_000_000:
            commands.append("stop")

    it.tick_until(commands, after_step, 10.0)
    other.join(10)
    assert done.is_set(), "the changes never got the lock while the loop stepped"
    assert -20 < it.variables()["n"] <= 0 and it._lock.waiting == 0
    assert _is_free(it._lock)


def test_a_thread_waiting_for_the_lock_gets_it_at_the_end_of_the_free_loops_step() -> None:
    it = lrp.Interpreter(COUNTER, clock=ManualClock())
    lock = it._lock
    seen: dict[int, int] = {}
    commands: list[str] = []
    other = threading.Thread(target=lambda: it.set_variable("n", 100))

    def after_step(_ms: float) -> None:
        step = it.step_count
        seen[step] = it.variables()["n"]
        if step == 5:  # held by the loop now: the other thread waits in line
            other.start()
            while not lock.waiting:
                threading.Event().wait(0.001)
        if step == 7:
            commands.append("stop")

    it.tick_until(commands, after_step, 10.0)
    other.join(10)
    # the change came in between steps 5 and 6, not later
    assert seen == {1: 1, 2: 2, 3: 3, 4: 4, 5: 5, 6: 101, 7: 102}
    assert _is_free(lock) and lock.waiting == 0


def test_queries_from_other_threads_answer_at_once_while_the_free_loop_holds_the_lock() -> None:
    it = lrp.Interpreter(COUNTER, clock=ManualClock())
    answers: list[object] = []
    commands: list[str] = []

    def after_step(_ms: float) -> None:
        if it.step_count == 3:  # the loop holds the lock until the next step's end
            asking = threading.Thread(target=lambda: answers.extend(
                (it.variables(), it.active_states(), it.view().step)))
            asking.start()
            asking.join(60)
            assert not asking.is_alive(), "a query waited for the loop"
            commands.append("stop")

    it.tick_until(commands, after_step, 10.0)
    n, active, step = answers
    assert active == ["m/a"] and step <= 3 and n == {"n": step}  # the published view
    assert it.view().step == 3  # between steps, with the lock free: exact


def test_a_signal_in_after_step_ends_the_free_loop_with_the_lock_free() -> None:
    it = lrp.Interpreter(COUNTER, clock=ManualClock())

    def after_step(_ms: float) -> None:
        if it.step_count == 3:
            raise KeyboardInterrupt("in after_step")

    with pytest.raises(KeyboardInterrupt, match="in after_step"):
        it.tick_until([], after_step, 10.0)
    assert _is_free(it._lock) and it.step_count == 3
    assert not it.cut_short  # the step itself completed
    assert _in_thread(lambda: it.set_variable("n", 0)) is None
    it.tick()
    assert it.variables()["n"] == 1
