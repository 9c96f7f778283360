"""The replay's clock follows a recording on a clock that moves by itself (issue 9).

On ROS (or real time) time passes inside blocks and between steps, so an ``ontime`` check
reads a time later than the step's start. The recording keeps every clock reading the
interpreter took; the replay hands the same ones back, so an unchanged program with
``ontime`` reproduces the recorded transitions at the recorded times. No ROS: a clock that
moves a little at every reading and a lot when a block is slow stands for ROS time. The run
goes through the real `Runner` and `RecordedBackend`, as ``lrp run --record`` does.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from lrp.cli.record import RecordedBackend
from lrp.language import parse
from lrp.recording import read_recording, replay
from lrp.recording.clock_tap import ClockTap
from lrp.recording.replay import ReplayClock, divergence, record_steps
from lrp.runtime import Interpreter
from lrp.runtime.runner import Runner

# `slow()` stands for creating a subscriber (tens of ms); `wait` on a reading that is late
# by a step or not decides `ontime`, and `lrp.now()` is read inside a block.
PROGRAM = """
(var ticks := [0])
(var seen := [[]])
(machine m
  (state a (onentry [slow(23)]) (running [ticks = ticks + 1]))
  (state b (onentry [slow(41); seen.append(round(lrp.now(), 6))]))
  (ontime 57 a -> b t-ab)
  (ontime 31 b -> a t-ba))
(spawn m a)
"""


class MovingClock:
    """Time that passes by itself: 0.37 ms at every reading, 25.3 ms between steps."""

    def __init__(self) -> None:
        self.t = 1000.0

    def now(self) -> float:
        self.t += 0.37
        return self.t

    def sleep(self, ms: float) -> None:
        self.t += max(ms, 0.0)


class MovingBackend:
    def __init__(self) -> None:
        self.clock = MovingClock()

    def setup(self) -> None:
        pass

    def bindings(self) -> dict[str, Any]:
        def slow(ms: float) -> None:  # real time passes, not through the clock's sleep
            self.clock.t += ms

        return {"slow": slow}

    def on_record(self, event: Any) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        self.clock.t += 25.3

    def summary(self) -> list[tuple[str, str]]:
        return []

    def close(self) -> None:
        pass


def record(path, steps: int = 120):
    backend = RecordedBackend(MovingBackend(), str(path))
    backend.setup()
    assert isinstance(backend.clock, ClockTap)

    def make(program, subscribers):
        it = Interpreter(program, backend.bindings(), backend.clock, subscribers=subscribers)
        backend.started(it)
        return it

    runner = Runner(backend, parse(PROGRAM), observers=[backend.on_record], make=make,
                    should_stop=lambda r: "done" if r.steps >= steps else None)
    try:
        assert runner.run() == "done"
    finally:
        backend.close()
    assert runner.interpreter is not None
    return runner.interpreter


def test_an_unchanged_program_with_ontime_replays_the_recorded_transitions_exactly(tmp_path):
    path = tmp_path / "run.mcap"
    recorded_it = record(path)
    recording = read_recording(path)
    assert recording.format == 2 and recording.start_clock is not None
    assert all(c for c in recording.step_clocks)  # every step read the clock
    assert recording.start_clock[0] == 0.0  # the interpreter's start
    # a step starts later than the one before ended: time passed between them
    (_, _, end1), (_, start2, _) = recording.steps[:2]
    assert start2 > end1
    transitions = recording.transitions()
    assert len(transitions) > 20

    result = replay(recording)
    strip = [{k: v for k, v in r.items() if k != "t"} for r in recording.records]
    assert result.records == strip  # every record, at the very recorded times
    assert divergence(recording.records, result.records) == []
    assert recorded_it.variables()["seen"]  # lrp.now() was read inside blocks


def test_without_the_readings_the_same_recording_replays_off(tmp_path):
    """The old way is what the readings fix: a format 1 file had no readings, and each
    step's start was where the step before ended, so the time that passed between steps
    was lost. The same run written that way replays off: the test above can fail."""
    path = tmp_path / "run.mcap"
    record(path)
    recording = read_recording(path)
    steps = recording.steps
    as_before = [(step, steps[i - 1][2] if i else start, end)
                 for i, (step, start, end) in enumerate(steps)]
    old = dataclasses.replace(recording, format=1, start_clock=None, steps=as_before,
                              step_clocks=[None] * len(steps))
    result = replay(old)
    lines = divergence(old.records, result.records, record_steps(old.records, old.steps),
                       result.record_steps)
    assert lines and lines[0].startswith("first divergence"), lines


def test_the_replay_clock_hands_out_readings_in_order_and_never_goes_back():
    clock = ReplayClock()
    clock.follow([0.0, 1.5, 1.5, 4.0])
    assert [clock.now() for _ in range(6)] == [0.0, 1.5, 1.5, 4.0, 4.0, 4.0]  # then stays
    assert clock.current() == 4.0
    clock.follow([3.0, 9.0])  # earlier than now: not back in time
    assert clock.now() == 4.0 and clock.now() == 9.0
    clock.sleep(5)
    assert clock.now() == 14.0
    clock.set(20.0)  # a step of a recording without readings
    assert clock.now() == 20.0 and clock.now() == 20.0


def test_the_tap_keeps_the_readings_of_a_segment_as_interpreter_times():
    inner = MovingClock()
    tap = ClockTap(inner)
    it = Interpreter("(machine m (state s))\n(spawn m s)", {}, tap)
    start = tap.segment(it.time)
    assert start[0] == 0.0 and start == sorted(start)
    tap.open()
    inside = [it.time() for _ in range(3)]
    assert tap.quietly(it.time) > inside[-1]  # a quiet reading is not kept
    assert tap.segment(it.time) == inside
    it.time()  # between segments: not kept
    tap.open()
    assert tap.segment(it.time) == []
