"""The loop of ticks (`Interpreter.tick_until`, ``lrp run --speed max``): what `tick()` looks
at after every step (breakpoint hits, the holdings, the wall clock of the views' cadence), it
looks at only when something asks for it or, for the clock, every so many steps. These tests
drive the views' clock by hand (`it._wall`): one wall-clock "microsecond" per call of
`after_step` is a step of that length, whatever the machine's speed."""

from __future__ import annotations

import threading
import time

import lrp
from lrp.runtime.interpreter import LOOK_EVERY_MAX, VIEW_EVERY_S

COUNTER = "(var n := [0]) (machine m (state a (running [n = n + 1]))) (spawn m a)"


class Wall:
    """A wall clock moved by hand; counts its readings."""

    def __init__(self) -> None:
        self.now = time.perf_counter()  # (what the views built so far were stamped with)
        self.readings = 0

    def __call__(self) -> float:
        self.readings += 1
        return self.now


def _watched(it: lrp.Interpreter) -> tuple[Wall, list[tuple[float, int]]]:
    """Put a hand-moved clock under `it`'s views and note (clock, step) of each view built."""
    wall = Wall()
    it._wall = wall  # type: ignore[attr-defined]
    built: list[tuple[float, int]] = []
    build = it._build_view

    def noted(now: float) -> None:
        built.append((now, it.step_count))
        build(now)

    it._build_view = noted  # type: ignore[method-assign]
    return wall, built


def _loop(it: lrp.Interpreter, wall: Wall, steps: int, step_s: object) -> None:
    """`tick_until` for `steps` steps, each `step_s(step)` long on `wall` (s)."""
    commands: list[str] = []
    start = it.step_count

    def after_step(_ms: float) -> None:
        taken = it.step_count - start
        wall.now += step_s(taken)  # type: ignore[operator]
        if taken >= steps:
            commands.append("stop")

    it.tick_until(commands, after_step, 10.0)
    assert it.step_count == start + steps


def test_fast_steps_read_the_clock_now_and_then_and_keep_the_views_cadence(clock):
    it = lrp.Interpreter(COUNTER, clock=clock)
    wall, built = _watched(it)
    _loop(it, wall, 20_000, lambda _step: 10e-6)  # 0.2 s of 10 µs steps
    assert it.variables()["n"] == 20_000
    # about one reading per VIEW_EVERY_S / LOOK_PARTS (1.25 ms, 125 steps) once the
    # reading interval has grown (doubling from 1), not one per step
    assert 100 < wall.readings < 20_000 / 50
    # a view every VIEW_EVERY_S (5 ms), built at most a reading interval later
    gaps = [later[0] - earlier[0] for earlier, later in zip(built, built[1:], strict=False)]
    assert len(built) >= 35 and all(VIEW_EVERY_S <= gap <= 1.5 * VIEW_EVERY_S for gap in gaps)


def test_steps_that_get_slow_are_followed_by_a_view_each(clock):
    it = lrp.Interpreter(COUNTER, clock=clock)
    wall, built = _watched(it)
    # 5,000 steps of 10 µs, then 10 ms each (longer than VIEW_EVERY_S)
    _loop(it, wall, 5_000 + 2 * LOOK_EVERY_MAX, lambda step: 10e-6 if step < 5_000 else 0.01)
    slow = [step for _, step in built if step > 5_000 + LOOK_EVERY_MAX]
    assert slow == list(range(5_001 + LOOK_EVERY_MAX, 5_001 + 2 * LOOK_EVERY_MAX))
    reading = wall.readings
    _loop(it, wall, 10, lambda _step: 0.01)
    assert wall.readings == reading + 10  # one reading per slow step


def test_a_reader_that_finds_a_stale_view_has_the_running_step_publish_one(clock):
    # After fast steps the loop reads the clock only every ~125 steps; a step that then
    # takes long (a block that waits) would leave the view as it was for as many steps.
    inside, release = threading.Event(), threading.Event()
    due: list[int] = []

    def hold(n: int) -> None:
        if n == 3_001:
            due.append(it._look_at)  # type: ignore[attr-defined]  # the next reading
            inside.set()
            assert release.wait(60)

    it = lrp.Interpreter("(var n := [0]) (machine m (state a (running [n = n + 1; hold(n)])))"
                         " (spawn m a)", {"hold": hold}, clock)
    wall, built = _watched(it)
    views: list[lrp.runtime.view.RunView] = []
    looped = threading.Thread(target=_loop, args=(it, wall, 3_010, lambda _step: 10e-6))
    looped.start()
    assert inside.wait(60)  # step 3,001 waits in its block
    wall.now += 1.0
    before = len(built)
    reader = threading.Thread(target=lambda: views.append(it.last_view()))
    reader.start()
    reader.join(60)
    release.set()
    looped.join(60)
    assert not looped.is_alive() and due[0] > 3_001  # no reading was due after it
    assert views and views[0].step < 3_001  # the view published before, at once
    assert built[before][1] == 3_001  # the end of the step that waited published one


def test_a_breakpoint_set_during_the_loop_pauses_it_at_the_end_of_the_step_it_hits(clock):
    program = """
    (var n := [0])
    (machine m (state a (running [n = n + 1; maybe_break(n)])) (state b)
      (on far a -> b) (event far [n >= 2500]))
    (spawn m a)
    """
    box: list[lrp.Interpreter] = []

    def maybe_break(n: int) -> None:
        if n == 2000:  # the loop reads the clock every ~125 steps by now
            box[0].breakpoints.add("m/b")

    it = lrp.Interpreter(program, {"maybe_break": maybe_break}, clock)
    box.append(it)
    wall, _ = _watched(it)
    commands: list[object] = []
    hits: list[lrp.Record] = []

    def heard(record: lrp.Record) -> None:  # as the runner does: a command ends the loop
        hits.append(record)
        commands.append(record)

    it.subscribe(lrp.runtime.notices.wants("breakpoint")(heard))

    def after_step(_ms: float) -> None:
        wall.now += 10e-6
        if it.step_count >= 4_000:
            commands.append("stop")

    it.tick_until(commands, after_step, 10.0)
    assert [(r.name, r.step) for r in hits] == [("m/b", 2501)]
    assert it.paused and it.step_count == 2501 and it.active_states() == ["m/b"]


class Handle:
    pass


def test_holdings_watched_from_a_block_during_the_loop_are_looked_at_after_each_step(clock):
    released: list[int] = []
    box: list[lrp.Interpreter] = []

    def watch() -> None:
        box[0].on_release((Handle,), lambda _handle: released.append(box[0].step_count))

    program = """
    (var n := [0]) (var h := [make()])
    (machine m (state a (running [n = n + 1; watch() if n == 2000 else None
                                  h = None if n == 2300 else h])))
    (spawn m a)
    """
    it = lrp.Interpreter(program, {"make": Handle, "watch": watch}, clock)
    box.append(it)
    wall, _ = _watched(it)
    _loop(it, wall, 3_000, lambda _step: 10e-6)
    assert released == [2300]
