"""``ros.action(name, type)``: an action client a state can send a goal from and an event can
wait on (`.done`), with the latest `.feedback`, the `.result` and `.cancel()`.

The transport's client reports goal progress from a ROS thread; this handle only stores it
under a lock, so blocks read a consistent view during a step.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from .api import Handle, Transport
from .messages import build, goal_class, resolve, wait_timeout


class Action(Handle):
    """One action client; one goal at a time (a new `send` replaces the tracked goal)."""

    def __init__(self, transport: Transport, name: str, type_: str,
                 on_close: Callable[[Handle], None], timeout: float = 1.0) -> None:
        self.name = name
        self.type = type_
        self.cls = resolve(type_, "action")
        self.timeout = float(timeout)
        self._on_close = on_close
        self._client = transport.action_client(name, self.cls)
        self._lock = threading.Lock()
        self._goal = 0
        self._state: dict[str, Any] = {"status": "idle", "result": None, "feedback": None}
        self._token: Any = None

    def send(self, goal: object = None, /, **fields: Any) -> None:
        """Send a goal (a Goal message or a dict, then keyword fields); returns at once.

        Every keyword is a Goal field (one called ``goal`` too), except ``timeout`` when the
        Goal has no such field: the seconds to wait for a server, else `self.timeout`.
        Raises TimeoutError if no server of this action answers in time."""
        self._check_open(f"action client {self.name}")
        cls = goal_class(self.cls)
        timeout = wait_timeout(cls, fields, self.timeout)
        message = build(cls, goal, fields)
        with self._lock:
            self._goal += 1
            number = self._goal
            self._state = {"status": "sent", "result": None, "feedback": None}

        def report(**changes: Any) -> None:  # from a ROS thread
            with self._lock:
                if number == self._goal:
                    self._state = {**self._state, **changes}

        self._token = self._client.send(message, report, float(timeout))

    @property
    def status(self) -> str:
        """idle, sent, accepted, rejected, succeeded, aborted, canceled."""
        return str(self._state["status"])

    @property
    def done(self) -> bool:
        """The goal has ended (succeeded, aborted, canceled or rejected)."""
        return self.status in ("succeeded", "aborted", "canceled", "rejected")

    @property
    def result(self) -> Any:
        """The result message once done (None before)."""
        return self._state["result"]

    @property
    def feedback(self) -> Any:
        """The latest feedback message (None before any)."""
        return self._state["feedback"]

    def cancel(self) -> None:
        """Ask the server to cancel the current goal."""
        if self._token is not None and not self.done:
            self._client.cancel(self._token)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self._client.destroy()
            self._on_close(self)

    def __repr__(self) -> str:
        return f"<ros.action {self.name} {self.type} {self.status}>"
