"""What LRP blocks see as ``ros``: publishers, subscribers, services, actions, params, time, log.

The same API for ROS 2 and ROS 1; a `Transport` (`lrp.ros.ros2`, `lrp.ros.ros1`) does the
talking. ROS callbacks never run LRP code: a subscriber's callback only stores the message
under a lock, and blocks read it during a step. Every handle (`Publisher`, `Subscriber`,
`Action`) can be closed, and is closed when no variable holds it any more.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from typing import Any, Protocol

from .messages import MessageError, build, field_types, resolve, type_name, wait_timeout


class Transport(Protocol):
    """One ROS node as the block API needs it (all methods are called on the interpreter's
    thread, except the callbacks they are given, which run on a ROS thread)."""

    def create_publisher(self, topic: str, cls: type, qos: dict[str, Any]) -> Any: ...

    def publish(self, raw: Any, message: Any) -> None: ...

    def destroy_publisher(self, raw: Any) -> None: ...

    def create_subscription(self, topic: str, cls: type, qos: dict[str, Any],
                            callback: Callable[[Any], None]) -> Any: ...

    def destroy_subscription(self, raw: Any) -> None: ...

    def call(self, service: str, cls: type, request: Any, timeout: float) -> Any: ...

    def action_client(self, name: str, cls: type) -> Any: ...

    def param(self, name: str, default: Any) -> Any: ...

    def now_seconds(self) -> float: ...

    def log(self, level: str, text: str) -> None: ...

    def graph_name(self, topic: str) -> str: ...


class Tap(Protocol):
    """What a recording (``lrp run --record``) is told, on the interpreter's thread: each new
    message a block reads from a subscriber, each message published, each parameter read."""

    def read(self, subscriber: Subscriber, message: Any, age_s: float, count: int) -> None: ...

    def published(self, publisher: Publisher, message: Any) -> None: ...

    def param(self, name: str, value: Any) -> None: ...


class Handle:
    """Something a block created that holds ROS resources until `close()`."""

    closed = False

    def close(self) -> None:
        raise NotImplementedError

    def _check_open(self, what: str) -> None:
        if self.closed:
            raise RuntimeError(f"{what} was closed: the variable that held it was "
                               "re-initialised or removed; create a new one")


class Publisher(Handle):
    """``ros.publisher(topic, type)``: ``.publish(msg=None, **fields)`` sends one message."""

    def __init__(self, transport: Transport, topic: str, type_: str, qos: dict[str, Any],
                 on_close: Callable[[Handle], None], tap: Tap | None = None) -> None:
        self.topic = topic
        self.type = type_
        self.cls = resolve(type_)
        self._transport = transport
        self._on_close = on_close
        self._tap = tap
        self._raw = transport.create_publisher(topic, self.cls, qos)
        self.published = 0

    def publish(self, msg: object = None, /, **fields: Any) -> None:
        """Send `msg` (a message, a nested dict, or None for all-zero), then `fields` set
        (any field name: `msg` is positional only)."""
        self._check_open(f"publisher on {self.topic}")
        message = build(self.cls, msg, fields)
        self._transport.publish(self._raw, message)
        self.published += 1
        if self._tap is not None:
            self._tap.published(self, message)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self._transport.destroy_publisher(self._raw)
            self._on_close(self)

    def __repr__(self) -> str:
        state = " closed" if self.closed else ""
        return f"<ros.publisher {self.topic} {self.type}{state}>"


class Subscriber(Handle):
    """``ros.subscriber(topic, type)``: `.value` (latest message or None), `.age` (s since it
    arrived, inf before any), `.count` (messages so far)."""

    def __init__(self, transport: Transport, topic: str, type_: str, qos: dict[str, Any],
                 clock: Callable[[], float], on_close: Callable[[Handle], None],
                 tap: Tap | None = None) -> None:
        self.topic = topic
        self.type = type_
        self.cls = resolve(type_)
        self._transport = transport
        self._clock = clock
        self._on_close = on_close
        self._tap = tap
        self._told: tuple[Any, float, int] | None = None
        self.reads = 0  # how often a block read it (a recording replays reads in order)
        self._lock = threading.Lock()
        self._latest: tuple[Any, float, int] = (None, -math.inf, 0)
        self._raw = transport.create_subscription(topic, self.cls, qos, self._arrived)

    def _arrived(self, message: Any) -> None:  # on a ROS thread: store, nothing else
        stamp = self._clock()
        with self._lock:
            self._latest = (message, stamp, self._latest[2] + 1)

    def _read(self) -> tuple[Any, float, int]:
        """The latest message, its arrival and the count; a recording hears of each new
        one the program reads (once)."""
        latest = self._latest
        self.reads += 1
        if self._tap is not None and latest is not self._told and latest[0] is not None:
            self._told = latest
            self._tap.read(self, latest[0], max(0.0, self._clock() - latest[1]), latest[2])
        return latest

    @property
    def value(self) -> Any:
        return self._read()[0]

    @property
    def age(self) -> float:
        stamp = self._read()[1]
        return math.inf if stamp == -math.inf else max(0.0, self._clock() - stamp)

    @property
    def count(self) -> int:
        return self._read()[2]

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self._transport.destroy_subscription(self._raw)
            self._on_close(self)

    def __repr__(self) -> str:
        state = " closed" if self.closed else ""
        return f"<ros.subscriber {self.topic} {self.type} count={self._latest[2]}{state}>"


class Log:
    """``ros.log.info(...)`` and friends: the node's ROS log."""

    def __init__(self, transport: Transport) -> None:
        self._transport = transport

    def _write(self, level: str, parts: tuple[object, ...]) -> None:
        self._transport.log(level, " ".join(map(str, parts)))

    def debug(self, *parts: object) -> None:
        self._write("debug", parts)

    def info(self, *parts: object) -> None:
        self._write("info", parts)

    def warn(self, *parts: object) -> None:
        self._write("warn", parts)

    warning = warn

    def error(self, *parts: object) -> None:
        self._write("error", parts)


class Ros:
    """The ``ros`` object of LRP blocks. Handles it made stay open until closed, or until
    the backend is told no variable holds them (`release`)."""

    def __init__(self, transport: Transport) -> None:
        self._transport = transport
        self.log = Log(transport)
        self.handles: list[Handle] = []
        self.tap: Tap | None = None  # set before the program starts, by a recording

    def _forget(self, handle: Handle) -> None:
        if handle in self.handles:
            self.handles.remove(handle)

    def publisher(self, topic: str, type: str, **qos: Any) -> Publisher:
        """A publisher of `type` (``pkg/Type`` or ``pkg/msg/Type``) on `topic`."""
        handle = Publisher(self._transport, topic, type, qos, self._forget, self.tap)
        self.handles.append(handle)
        return handle

    def subscriber(self, topic: str, type: str, **qos: Any) -> Subscriber:
        """A subscription to `topic`; its latest message is `.value`."""
        handle = Subscriber(self._transport, topic, type, qos, self._transport.now_seconds,
                            self._forget, self.tap)
        self.handles.append(handle)
        return handle

    def call(self, service: str, type: str, request: object = None, /,
             **fields: Any) -> Any:
        """Call `service` and return its response. Keywords are Request fields, except
        ``timeout`` when the Request has no such field: TimeoutError after that many
        seconds [1.0]."""
        cls = resolve(type, "srv")
        request_cls = getattr(cls, "Request", None) or cls._request_class
        timeout = wait_timeout(request_cls, fields, 1.0)
        message = build(request_cls, request, fields)
        return self._transport.call(service, cls, message, timeout)

    def action(self, name: str, type: str, /, timeout: float = 1.0) -> Any:
        """A client of action `name`: `.send(goal)`, `.done`, `.result`, ...; `timeout` is
        how long `send` waits for a server by default."""
        from .actions import Action

        handle = Action(self._transport, name, type, self._forget, timeout)
        self.handles.append(handle)
        return handle

    def param(self, name: str, default: Any = None) -> Any:
        """The node's parameter `name`, or `default` if it is not set."""
        value = self._transport.param(name, default)
        if self.tap is not None:
            self.tap.param(name, value)
        return value

    def graph_name(self, topic: str) -> str:
        """`topic` as the ROS graph knows it (resolved under the node's namespace)."""
        return self._transport.graph_name(topic)

    def now(self) -> float:
        """ROS time in seconds (the /clock under use_sim_time)."""
        return self._transport.now_seconds()

    def fields(self, type: str) -> dict[str, str]:
        """The fields of message type `type` and their types."""
        return field_types(resolve(type))

    def print(self, *parts: object, sep: str = " ", **_: Any) -> None:
        """``print`` in blocks while running as a node: to the ROS log (info)."""
        self._transport.log("info", sep.join(map(str, parts)))

    def close_all(self) -> None:
        for handle in tuple(self.handles):
            handle.close()

    def __repr__(self) -> str:
        return f"<ros: {len(self.handles)} open handles>"


__all__ = ["Handle", "Log", "MessageError", "Publisher", "Ros", "Subscriber", "Tap", "Transport",
           "type_name"]
