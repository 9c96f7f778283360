"""ROS runs in a recording (``lrp run FILE --ros2 --record run.mcap``): the tap that writes
what the program read from each subscribed topic and what it published.

`RosTap` is the `lrp.ros.api.Tap` of a recorded run. Each new message a block reads from a
subscriber goes to ``/ros/read<topic>`` (one channel per topic, named by its graph name),
each message published to ``/ros/publish<topic>``, each parameter read to ``/ros/param``.
Messages are JSON: ``{"t", "name", "type", "count", "received", "reads", "message"}``, where
`message` is the ROS message as nested fields, under a JSON schema made from its type, so
Foxglove plots ``message.data`` over time. Imported only when a ROS run is recorded.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..ros.messages import field_types, resolve, to_dict
from . import channels as ch
from .recorder import Recorder

_SCALARS = {
    "bool": "boolean", "boolean": "boolean", "string": "string", "wstring": "string",
    **dict.fromkeys(("byte", "char", "octet", "int8", "uint8", "int16", "uint16", "int32",
                     "uint32", "int64", "uint64"), "integer"),
    **dict.fromkeys(("float", "double", "float32", "float64"), "number"),
}


def message_schema(cls: type, depth: int = 0) -> dict[str, Any]:
    """A JSON schema of message class `cls` (nested messages and arrays too)."""
    properties = {name: _field_schema(kind, depth)
                  for name, kind in field_types(cls).items()}
    return {"type": "object", "properties": properties}


def _field_schema(kind: str, depth: int) -> dict[str, Any]:
    base = kind.split("<=")[0]
    if base.endswith("]") or base.startswith("sequence<"):
        element = base[9:].split(",")[0].rstrip(">") if base.startswith("sequence<") \
            else base[:base.index("[")]
        return {"type": "array", "items": _field_schema(element, depth)}
    if base in _SCALARS:
        return {"type": _SCALARS[base]}
    if base in ("time", "duration"):  # ROS 1 builtins
        return {"type": "object", "properties": {"secs": {"type": "integer"},
                                                 "nsecs": {"type": "integer"}}}
    if depth > 8:
        return {}
    try:
        nested = resolve("std_msgs/Header" if base == "Header" else base)
    except Exception:  # noqa: BLE001 - a type we cannot load: any value
        return {}
    return message_schema(nested, depth + 1)


def _record_schema(title: str, cls: type) -> dict[str, Any]:
    return ch.schema(title, {
        "name": {"type": "string", "description": "the topic as the program names it"},
        "type": {"type": "string"},
        "count": {"type": "integer", "description": "messages received so far"},
        "received": {"type": "number", "description": "interpreter time it arrived, ms"},
        "reads": {"type": "integer", "description": "reads of this subscriber so far"},
        "message": message_schema(cls),
    }, ["name", "type", "message"])


class RosTap:
    """Writes a ROS run's topic traffic into `recorder`. `guard(action, *args)` runs each
    write (the recorded backend's: a full disk stops the recording, not the robot)."""

    def __init__(self, recorder: Recorder, graph_name: Callable[[str], str],
                 guard: Callable[..., None]) -> None:
        self._recorder = recorder
        self._graph_name = graph_name
        self._guard = guard
        self._topics: dict[tuple[str, str, str], str] = {}  # (kind, topic, type) -> channel

    def started(self, version: int, node: str, origin_s: float) -> None:
        self._guard(self._recorder.write, ch.ROS_NODE, 0.0,
                    {"version": version, "node": node, "origin": origin_s})

    def _channel(self, kind: str, handle: Any) -> str:
        key = (kind, handle.topic, handle.type)
        channel = self._topics.get(key)
        if channel is None:
            prefix = ch.ROS_READ if kind == "read" else ch.ROS_PUBLISH
            graph = self._graph_name(handle.topic)
            channel = prefix + (graph if graph.startswith("/") else "/" + graph)
            title = f"lrp.Ros{kind.capitalize()} {handle.type}"
            self._recorder.channel(channel, title, _record_schema(title, handle.cls))
            self._topics[key] = channel
        return channel

    def read(self, subscriber: Any, message: Any, age_s: float, count: int) -> None:
        now = self._recorder.now()
        self._guard(self._write, "read", subscriber, now, {
            "count": count, "received": now - age_s * 1000.0, "reads": subscriber.reads,
            "message": to_dict(message)})

    def published(self, publisher: Any, message: Any) -> None:
        self._guard(self._write, "publish", publisher, self._recorder.now(),
                    {"message": to_dict(message)})

    def param(self, name: str, value: Any) -> None:
        self._guard(self._recorder.write, ch.ROS_PARAM, self._recorder.now(),
                    {"name": name, "value": value})

    def _write(self, kind: str, handle: Any, now: float, data: dict[str, Any]) -> None:
        self._recorder.write(self._channel(kind, handle), now,
                             {"name": handle.topic, "type": handle.type, **data})
