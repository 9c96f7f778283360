"""Writing a run to an MCAP file as it happens (``lrp run --record run.mcap``).

`Recorder` is a subscriber of the run (records, notifications, updates) plus two hooks:
`started(interpreter)` and `after_step(interpreter, record)`. `RecordingPort` sits between
the simulator and its devices and writes every sensor value the program reads and every
motor command it gives. Messages go into chunks of about `CHUNK_BYTES` (`ChunkedWriter`:
the `mcap` package's file, at less cost per message); a process killed mid-run leaves a
file that reads back up to its last complete chunk. Memory stays flat: a chunk is written
out as soon as it is full.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import IO, Any

from ..runtime import Interpreter, Notification, Record, UpdateResult
from ..runtime.devices import Pose, RobotPort, Wheel
from . import channels as ch
from .mcap_writer import ChunkedWriter

CHUNK_BYTES = 256 * 1024
_SCALARS = frozenset({int, float, str, bool, type(None)})
_MISSING = object()


def _plain(value: Any) -> Any:
    """`value` as JSON data (repr text for what JSON cannot hold)."""
    try:
        json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)
    return value


class Recorder:
    """Writes one run to `stream` (a binary file opened for writing)."""

    def __init__(self, stream: IO[bytes], *, robot: bool = False) -> None:
        self._stream = stream
        self.robot = robot  # the program ran on a robot (its devices are bound)
        self._writer = ChunkedWriter(stream, chunk_size=CHUNK_BYTES)
        self._writer.start(profile=ch.PROFILE, library=ch.LIBRARY)
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        for topic, (name, schema) in ch.SCHEMAS.items():
            self.channel(topic, name, schema)
        self._interpreter: Interpreter | None = None
        self.step_start = 0.0  # when the next step starts (set by `before_step` if known)
        self._values: dict[str, dict[str, Any]] = {}  # path ('' globals) -> name -> last
        self.closed = False
        self.now: Callable[[], float] = lambda: 0.0

    def channel(self, topic: str, name: str, schema: dict[str, Any]) -> None:
        """Add channel `topic` (JSON messages of JSON schema `name`), unless it exists: the
        channels of a robot's topics are added as the program subscribes to them."""
        if topic in self._channels:
            return
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(
                name=name, encoding="jsonschema", data=json.dumps(schema).encode())
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding="json", schema_id=self._schemas[name])

    def write(self, topic: str, time_ms: float, message: dict[str, Any]) -> None:
        if self.closed:
            return
        message = {"t": time_ms, **message}
        stamp = max(0, round(time_ms * 1e6))
        self._writer.add_message(self._channels[topic], stamp, ch.encode(message), stamp)

    # -- the run --------------------------------------------------------------------------

    def __call__(self, event: Any) -> None:
        """A subscriber: every record, notification and update of the run."""
        if isinstance(event, Record):
            self.write(ch.RECORD, event.time, event.to_dict())
        elif isinstance(event, Notification):
            self.write(ch.NOTIFICATION, event.time, event.to_dict())
        elif isinstance(event, UpdateResult) and self._interpreter is not None:
            it = self._interpreter
            if event.applied:
                self._program(it, event.to_dict())

    def started(self, interpreter: Interpreter, clock: list[float] | None = None) -> None:
        """The program started: its first version, and the variables it starts with.
        `clock`: the clock readings (interpreter ms) it took as it started, on a clock
        that moves by itself (`lrp.recording.clock_tap`)."""
        self._interpreter = interpreter
        self.now = interpreter.time
        self._program(interpreter, None, clock)
        self.step_start = interpreter.time()
        self._variables(interpreter, 0, self.step_start)

    def _program(self, it: Interpreter, update: dict[str, Any] | None,
                 clock: list[float] | None = None) -> None:
        program = it.program
        message = {
            "version": it.program_version, "step": it.step_count,
            "filename": program.filename, "text": program.source, "update": update,
            "robot": self.robot, "format": ch.FORMAT,
        }
        if clock is not None:
            message["clock"] = clock
        self.write(ch.PROGRAM, self.now(), message)

    def after_step(self, interpreter: Interpreter, end_ms: float, pose: Pose | None,
                   clock: list[float] | None = None) -> None:
        """Step `interpreter.step_count` ended at `end_ms`, having read `clock` (the
        readings in interpreter ms, when its clock moves by itself); unless `before_step`
        says otherwise, the next starts now."""
        step = interpreter.step_count
        message: dict[str, Any] = {"step": step, "start": self.step_start, "end": end_ms}
        if clock is not None:
            message["clock"] = clock
        self.write(ch.STEP, self.step_start, message)
        self._variables(interpreter, step, end_ms)
        if pose is not None:
            self.write(ch.POSE, end_ms, {"x": pose.x, "y": pose.y, "theta": pose.theta})
        self.step_start = end_ms if clock is not None else interpreter.time()

    def _variables(self, it: Interpreter, step: int, time_ms: float) -> None:
        scopes = {"": it.variables()}
        for instance in it.instances():
            scopes[instance.path] = instance.variables
        changed_globals: dict[str, Any] = {}
        changed: dict[str, dict[str, Any]] = {}
        for path, variables in scopes.items():
            seen = self._values.setdefault(path, {})
            for name, value in variables.items():
                if type(value) in _SCALARS:  # compared as they are: no text needed
                    old = seen.get(name, _MISSING)
                    if type(old) is type(value) and old == value:
                        continue
                    seen[name] = value
                    plain: Any = value
                else:  # containers may change in place: compare their JSON text
                    plain = _plain(value)
                    text = ("json", json.dumps(plain, default=repr))
                    if seen.get(name) == text:
                        continue
                    seen[name] = text
                if path:
                    changed.setdefault(path, {})[name] = plain
                else:
                    changed_globals[name] = plain
        for path in [p for p in self._values if p not in scopes]:
            del self._values[path]  # a stopped instance: forget it, keep memory flat
        if changed_globals or changed or step == 0:
            self.write(ch.VARIABLES, time_ms, {"step": step, "globals": changed_globals,
                                               "instances": changed})

    def close(self) -> None:
        """Write the summary and the end of the file (the stream stays open)."""
        if not self.closed:
            self.closed = True
            self._writer.finish()


class RecordingPort:
    """A `RobotPort` that forwards to `port` and records what passes: sensor reads (the
    values the program saw) and motor commands."""

    def __init__(self, port: RobotPort, recorder: Recorder) -> None:
        self._port = port
        self._recorder = recorder

    def queue_travel(self, wheel: Wheel, travel: float) -> None:
        self._port.queue_travel(wheel, travel)
        self._recorder.write(ch.COMMAND, self._recorder.now(),
                             {"wheel": wheel.name.lower(), "travel": travel})

    def stop_wheel(self, wheel: Wheel) -> None:
        self._port.stop_wheel(wheel)
        self._recorder.write(ch.COMMAND, self._recorder.now(),
                             {"wheel": wheel.name.lower(), "stop": True})

    def read_light(self) -> int:
        value = self._port.read_light()
        self._recorder.write(ch.LIGHT, self._recorder.now(), {"value": value})
        return value

    def read_bumper(self) -> bool:
        value = self._port.read_bumper()
        self._recorder.write(ch.BUMPER, self._recorder.now(), {"value": value})
        return value

    def read_range(self) -> float:
        value = self._port.read_range()
        self._recorder.write(ch.RANGE, self._recorder.now(), {"value": value})
        return value

    @property
    def pose(self) -> Pose:
        pose = self._port.pose
        self._recorder.write(ch.POSE_READ, self._recorder.now(),
                             {"x": pose.x, "y": pose.y, "theta": pose.theta})
        return pose
