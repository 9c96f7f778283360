"""Replaying a recording open-loop, and saying where an edited program first diverges.

The interpreter's clock follows the recording: it returns the clock readings the recorded
run took, one after the other (recordings of format 2 on a clock that moves by itself: ROS
time, real time), or else it is set to each recorded step's start time (`lrp.sleep` moves
it on as it did). Each sensor read returns the value the
recorded program read at that time: reads at the same instant are handed out in recorded
order (so an unchanged program, even with sensor noise, sees exactly what it saw), and a read
with no recorded value at its instant gets the latest one before it. Motor commands go
nowhere: open-loop, what the program does cannot change its inputs.
"""

from __future__ import annotations

import time as _time
from bisect import bisect_right
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..runtime import Interpreter, Record
from ..runtime.devices import Pose, Wheel, make_bindings
from . import channels as ch
from .reader import Recording

EPSILON_MS = 1e-6  # two times this close are the same instant (float sums differ slightly)
_NO_READS: tuple[float, ...] = ()


class ReplayClock:
    """A manual clock the replay sets to each recorded step's start, or (format 2) that
    returns the clock readings the recorded run took, one per reading, in order (`follow`):
    an unchanged program reads exactly the recorded times. Once a step's readings are used
    up (an edited program reads more often) it stays at the last; it never goes back."""

    def __init__(self) -> None:
        self._now = 0.0
        self._reads: Sequence[float] = _NO_READS
        self._next = 0

    def now(self) -> float:
        index = self._next
        if index < len(self._reads):
            self._next = index + 1
            value = self._reads[index]
            if value > self._now:
                self._now = value
        return self._now

    def current(self) -> float:
        """The time now, without taking a reading (for the replay's own reads)."""
        return self._now

    def sleep(self, ms: float) -> None:
        if ms > 0:
            self._now += ms

    def set(self, ms: float) -> None:
        self._reads, self._next = _NO_READS, 0
        if ms > self._now:
            self._now = ms

    def follow(self, reads: Sequence[float]) -> None:
        """Hand out `reads` (a recorded segment's clock readings) from now on."""
        self._reads, self._next = reads, 0


class Series:
    """One sensor's recorded reads, handed out as of the replay's time: the times and the
    values side by side, and a cursor that only moves on (replay time never goes back)."""

    def __init__(self, samples: list[tuple[float, Any]], default: Any) -> None:
        self._times = [time for time, _ in samples]
        self._values = [value for _, value in samples]
        self._next = 0
        self._current = samples[0][1] if samples else default

    def read(self, now: float) -> Any:
        """The value as of `now`: every read recorded before it is passed, and the first
        one recorded at it (within EPSILON_MS) is handed out."""
        times = self._times
        index = self._next
        if index < len(times) and times[index] <= now + EPSILON_MS:  # else: the same value
            before = now - EPSILON_MS
            while index < len(times) and times[index] < before:
                index += 1
            if index < len(times) and times[index] <= now + EPSILON_MS:
                index += 1
            self._current = self._values[index - 1]
            self._next = index
        return self._current


class ReplayPort:
    """The robot, as far as the program can tell: recorded sensors, ignored motors."""

    def __init__(self, recording: Recording, now: Callable[[], float],
                 on_command: Callable[[dict[str, Any]], None] | None = None) -> None:
        sensors = recording.sensors
        self.now = now
        self.commands = 0
        self._on_command = on_command
        self._light = Series(sensors.get(ch.LIGHT, []), 0)
        self._bumper = Series(sensors.get(ch.BUMPER, []), False)
        self._range = Series(sensors.get(ch.RANGE, []), 0.0)
        self._pose = Series(sensors.get(ch.POSE_READ, []), (0.0, 0.0, 0.0))

    # a motor command: counted, and traced as a ``command`` record; it moves nothing
    def queue_travel(self, wheel: Wheel, travel: float) -> None:
        self.commands += 1
        if self._on_command is not None:
            self._on_command({"time": self.now(), "kind": "command", "wheel": wheel.value,
                              "travel": travel})

    def stop_wheel(self, wheel: Wheel) -> None:
        self.commands += 1
        if self._on_command is not None:
            self._on_command({"time": self.now(), "kind": "command", "wheel": wheel.value,
                              "stop": True})

    def read_light(self) -> int:
        return int(self._light.read(self.now()))

    def read_bumper(self) -> bool:
        return bool(self._bumper.read(self.now()))

    def read_range(self) -> float:
        return float(self._range.read(self.now()))

    @property
    def pose(self) -> Pose:
        x, y, theta = self._pose.read(self.now())
        return Pose(float(x), float(y), float(theta))


@dataclass
class ReplayResult:
    """The replayed run: its records (as trace dicts), steps, wall time and commands."""

    records: list[dict[str, Any]] = field(default_factory=list)
    record_steps: list[int] = field(default_factory=list)  # the step of each record
    steps: int = 0
    wall_s: float = 0.0
    simulated_ms: float = 0.0
    commands: int = 0

    def transitions(self) -> list[dict[str, Any]]:
        return [r for r in self.records if r.get("kind") == "transition"]


def replay(
    recording: Recording,
    program: str | None = None,
    filename: str = "<program>",
    *,
    observer: Callable[[Any], None] | None = None,
    pace: Callable[[float], None] | None = None,
) -> ReplayResult:
    """Re-run the recorded program (or `program`, an edited text) on the recorded inputs.

    Without `program`, the recorded live updates are applied where they were; with one,
    only it runs. `pace(time_ms)` is called before each step (to wait for wall time).
    """
    first = recording.programs[0]
    text = program if program is not None else first.text
    updates = [] if program is not None else list(recording.programs[1:])
    clock = ReplayClock()
    port_now: list[Callable[[], float]] = [clock.now]
    result = ReplayResult()

    def command(data: dict[str, Any]) -> None:
        if observer is not None:
            observer(data)

    # without an observer a motor command is only counted: no record is made for nobody
    port = ReplayPort(recording, clock.now, command if observer is not None else None)
    published = [0]
    # how far into the recording the reads of a ROS run may look (ROS time moves during a
    # step): the recorded step's end while it is replayed, the next step's start between
    horizon = [recording.steps[0][1] if recording.steps else 0.0]

    def ros_command(what: dict[str, Any]) -> None:  # a ROS publish of the replayed program
        published[0] += 1
        command({"time": port_now[0](), "kind": "command", **what})

    at = [0]  # the step a record belongs to: the one running, or else the steps done

    def keep(event: Any) -> None:
        if isinstance(event, Record):
            result.records.append(event.to_dict())
            result.record_steps.append(at[0])
        if observer is not None:
            observer(event)

    started = _time.perf_counter()
    if recording.ros is not None:
        from .ros_replay import ros_bindings

        bindings = ros_bindings(recording, lambda: port_now[0](), ros_command,
                                lambda: horizon[0])
    else:
        bindings = make_bindings(port) if recording.robot else {}
    if recording.start_clock is not None:
        clock.follow(recording.start_clock)
    it = Interpreter(text, bindings, clock,
                     filename=filename if program is not None else first.filename,
                     subscribers=[keep])
    clocks = recording.step_clocks
    followed = recording.start_clock is not None or any(c is not None for c in clocks)
    # the replay's own reads (a sensor's, a ROS subscriber's) take no recorded reading; a
    # replay never pauses, so interpreter time is the clock less its start (0 when the
    # clock was at 0; with no recorded readings to hand out, the clock's time itself)
    origin = it.time() if recording.start_clock is None else 0.0
    if recording.start_clock is not None or (not followed and origin == 0.0):
        port_now[0] = clock.current
    else:
        port_now[0] = it.time
    port.now = port_now[0]
    step_once = it.tick  # as the recorded run's loop stepped it: the same clock reads
    for index, (step, start, end) in enumerate(recording.steps):
        horizon[0] = start
        while updates and updates[0].step < step:
            version = updates.pop(0)
            if recording.format >= 2:  # at the time it was applied (format 1: as before)
                clock.set(version.time - origin)
            it.update(version.text)
        clock.set(start)  # the replay's own reads before the step's first reading: its start
        if followed:
            reads = clocks[index] if index < len(clocks) else None
            if reads is not None:
                clock.follow(reads)
        if pace is not None:
            pace(start)
        horizon[0] = end
        at[0] = index + 1
        step_once()
    result.steps = at[0]
    result.wall_s = _time.perf_counter() - started
    result.simulated_ms = recording.steps[-1][2] if recording.steps else 0.0
    result.commands = port.commands + published[0]
    return result


def _seconds(ms: float, digits: int = 2) -> str:
    return f"{ms / 1000.0:.{digits}f} s"


def _both(new_ms: float, old_ms: float) -> tuple[str, str]:
    """Two times in seconds, with as many decimals (2, up to 3) as it takes to tell them
    apart: `0.593 s instead of 0.587 s`, never `0.59 s instead of 0.59 s`."""
    digits = 2
    while digits < 3 and _seconds(new_ms, digits) == _seconds(old_ms, digits):
        digits += 1
    return _seconds(new_ms, digits), _seconds(old_ms, digits)


def record_steps(records: list[dict[str, Any]],
                 steps: list[tuple[int, float, float]]) -> list[int]:
    """The recorded step each record happened in (0 before the first; between two steps,
    the one before), from the steps' start times."""
    starts = [start for _, start, _ in steps]
    return [bisect_right(starts, float(r.get("time", 0.0)) + EPSILON_MS) for r in records]


def divergence(recorded: list[dict[str, Any]], replayed: list[dict[str, Any]],
               recorded_steps: list[int] | None = None,
               replayed_steps: list[int] | None = None) -> list[str]:
    """Where the replayed behaviour first differs from the recorded one, and the state
    entry counts that differ; empty when the transitions are the same, at the same times.

    With the step of each record (`record_steps`, `ReplayResult.record_steps`), a transition
    in the same step counts as at the same time: on ROS, time goes on during a step, and a
    replay's step runs at the recorded step's start."""
    lines: list[str] = []
    old = [(r, recorded_steps[i] if recorded_steps else None)
           for i, r in enumerate(recorded) if r.get("kind") == "transition"]
    new = [(r, replayed_steps[i] if replayed_steps else None)
           for i, r in enumerate(replayed) if r.get("kind") == "transition"]
    for index, ((a, a_step), (b, b_step)) in enumerate(zip(old, new, strict=False)):
        same = (a.get("instance"), a.get("name")) == (b.get("instance"), b.get("name"))
        if same and (abs(float(a["time"]) - float(b["time"])) <= EPSILON_MS
                     or (a_step is not None and a_step == b_step)):
            continue
        if same:
            new_at, old_at = _both(float(b["time"]), float(a["time"]))
            steps = (f", step {b_step} instead of {a_step}"
                     if a_step is not None and b_step is not None and new_at == old_at else "")
            lines.append(f"first divergence, transition {index + 1}: {b['name']} at "
                         f"{new_at} instead of {old_at}{steps} [instance {b['instance']}]")
        else:
            lines.append(f"first divergence, transition {index + 1}: at "
                         f"{_seconds(min(a['time'], b['time']))}, {b['instance']}: "
                         f"{b['name']} at {_both(b['time'], a['time'])[0]} instead of "
                         f"{a['name']} at {_both(b['time'], a['time'])[1]}")
        break
    else:
        if len(new) != len(old):
            shorter, longer = (new, old) if len(new) < len(old) else (old, new)
            extra = longer[len(shorter)][0]
            what = "no longer fires" if longer is old else "fires, which it did not"
            lines.append(f"first divergence, transition {len(shorter) + 1}: {extra['name']} "
                         f"at {_seconds(extra['time'])} {what} [instance {extra['instance']}]")
    if lines:
        counts_old = _entries(recorded)
        counts_new = _entries(replayed)
        for state in sorted(set(counts_old) | set(counts_new)):
            if counts_old[state] != counts_new[state]:
                lines.append(f"{state}: {counts_new[state]} entries instead of "
                             f"{counts_old[state]}")
    return lines


def _entries(records: list[dict[str, Any]]) -> Counter[str]:
    return Counter(f"{r['instance']}/{r['state']}" for r in records if r.get("kind") == "enter")
