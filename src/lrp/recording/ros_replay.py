"""Replaying a ROS run without ROS: the ``ros`` object of blocks, fed from the recording.

A subscriber's ``.value`` is the message the recorded program read as of the replay's time
(a `RecordedMessage`: its fields as attributes), with the recorded ``.count`` and an
``.age`` from its recorded arrival. ROS time goes on during a step, so a message read
during a recorded step is handed out at the same read of the subscriber (its n-th) in the
replayed step; one recorded before the replay's time is handed out at once. Publishing
goes nowhere: it is counted and traced as a ``command`` record. ``ros.param`` returns the
recorded value, ``ros.now()`` the recorded ROS time. Service calls and action goals were
not recorded: they raise, saying so. Nothing here imports ROS.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from .reader import Recording

EPSILON_MS = 1e-6
Sample = tuple[float, int, tuple[Any, float, int]]


class RecordedMessage:
    """A ROS message from a recording: fields as attributes, nested ones too."""

    __slots__ = ("_fields",)

    def __init__(self, fields: Mapping[str, Any]) -> None:
        self._fields = dict(fields)

    def __getattr__(self, name: str) -> Any:
        try:
            value = self._fields[name]
        except KeyError:
            raise AttributeError(f"recorded message has no field {name!r} (fields: "
                                 f"{', '.join(self._fields)})") from None
        return wrap(value)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, RecordedMessage):
            return self._fields == other._fields
        return NotImplemented

    def __hash__(self) -> int:
        return hash(repr(self._fields))

    def __repr__(self) -> str:
        return f"RecordedMessage({self._fields!r})"


def wrap(value: Any) -> Any:
    if isinstance(value, Mapping):
        return RecordedMessage(value)
    if isinstance(value, list):
        return [wrap(item) for item in value]
    return value


def plain(value: Any) -> Any:
    """A message given to a replayed ``publish`` as plain data."""
    if isinstance(value, RecordedMessage):
        return {name: plain(item) for name, item in value._fields.items()}
    if isinstance(value, Mapping):
        return {str(name): plain(item) for name, item in value.items()}
    if isinstance(value, list | tuple):
        return [plain(item) for item in value]
    return value


class ReplaySubscriber:
    """A recorded topic as the program read it."""

    def __init__(self, topic: str, type_: str, samples: list[Sample],
                 now: Callable[[], float], horizon: Callable[[], float]) -> None:
        self.topic = topic
        self.type = type_
        self.closed = False
        self.reads = 0
        self._samples = samples
        self._now = now
        self._horizon = horizon
        self._next = 0
        self._current: tuple[Any, float, int] = (None, -math.inf, 0)

    def _read(self) -> tuple[Any, float, int]:
        self.reads += 1
        now, horizon = self._now(), self._horizon() + EPSILON_MS
        samples, index = self._samples, self._next
        while index < len(samples) and (
                samples[index][0] < now - EPSILON_MS
                or (samples[index][0] <= horizon and samples[index][1] <= self.reads)):
            message, received, count = samples[index][2]
            self._current = (wrap(message), received, count)
            index += 1
        self._next = index
        return self._current

    @property
    def value(self) -> Any:
        return self._read()[0]

    @property
    def age(self) -> float:
        received = self._read()[1]
        return math.inf if received == -math.inf else max(0.0, self._now() - received) / 1000

    @property
    def count(self) -> int:
        return self._read()[2]

    def close(self) -> None:
        self.closed = True

    def __repr__(self) -> str:
        return f"<ros.subscriber {self.topic} {self.type} (replayed)>"


class ReplayPublisher:
    """Publishing in a replay: the command is traced and goes nowhere (open loop)."""

    def __init__(self, topic: str, type_: str,
                 command: Callable[[dict[str, Any]], None]) -> None:
        self.topic = topic
        self.type = type_
        self.closed = False
        self.published = 0
        self._command = command

    def publish(self, msg: object = None, /, **fields: Any) -> None:
        message = plain(msg) if msg is not None else {}
        if not isinstance(message, dict):
            raise TypeError(f"{self.type}: expected a message or a dict of its fields, "
                            f"got {msg!r}")
        message.update(plain(fields))
        self.published += 1
        self._command({"topic": self.topic, "type": self.type, "message": message})

    def close(self) -> None:
        self.closed = True

    def __repr__(self) -> str:
        return f"<ros.publisher {self.topic} {self.type} (replayed)>"


class _Log:
    def _drop(self, *parts: object) -> None:
        pass

    debug = info = warn = warning = error = _drop


class ReplayRos:
    """The ``ros`` object of a replayed ROS run."""

    def __init__(self, recording: Recording, now_ms: Callable[[], float],
                 command: Callable[[dict[str, Any]], None],
                 horizon: Callable[[], float]) -> None:
        self._recording = recording
        self._now = now_ms
        self._horizon = horizon
        self._command = command
        self._origin = float((recording.ros or {}).get("origin", 0.0))
        self.log = _Log()

    def subscriber(self, topic: str, type: str, **qos: Any) -> ReplaySubscriber:
        return ReplaySubscriber(topic, type, self._recording.topics.get(topic, []), self._now,
                                self._horizon)

    def publisher(self, topic: str, type: str, **qos: Any) -> ReplayPublisher:
        return ReplayPublisher(topic, type, self._command)

    def param(self, name: str, default: Any = None) -> Any:
        return self._recording.params.get(name, default)

    def now(self) -> float:
        return self._origin + self._now() / 1000.0

    def graph_name(self, topic: str) -> str:
        return topic

    def call(self, service: str, *args: Any, **fields: Any) -> Any:
        raise RuntimeError(f"ros.call({service!r}): service responses are not recorded, so "
                           "a replay cannot answer it")

    def action(self, name: str, *args: Any, **options: Any) -> Any:
        raise RuntimeError(f"ros.action({name!r}): action goals are not recorded, so a "
                           "replay cannot run them")

    def print(self, *parts: object, **_: Any) -> None:
        pass

    def __repr__(self) -> str:
        return "<ros (replayed)>"


def ros_bindings(recording: Recording, now_ms: Callable[[], float],
                 command: Callable[[dict[str, Any]], None],
                 horizon: Callable[[], float]) -> dict[str, Any]:
    """The bindings of a replayed ROS run: ``ros`` and a ``print`` that goes nowhere (it
    went to the ROS log). `horizon()` is the end of the recorded step being replayed (the
    start of the next one between steps)."""
    ros = ReplayRos(recording, now_ms, command, horizon)
    return {"ros": ros, "print": ros.print}
