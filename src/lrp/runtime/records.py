"""Records of what happened: transitions, entries, exits, notifications and updates.

The trace, the UI and the tests all read these. Each has a `kind` and a JSON-ready
`to_dict()`; subscribers receive them as they happen.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..language.errors import Codes, LRPSyntaxError


@dataclass(frozen=True, slots=True)
class Record:
    """A transition fired, or a state entered or exited, in instance `path` at `time` (ms).

    For ``transition``: `name` is its label, `source` and `target` the states. For ``enter``
    and ``exit``: `state` is the state. ``restart`` and ``start`` say why in `message`. For
    ``breakpoint`` (the run paused at the end of step `step`): `name` is the breakpoint,
    `message` what hit it.
    """

    kind: str  # "transition", "enter", "exit", "spawn", "stop", "restart", "breakpoint"
    time: float
    path: str
    name: str | None = None
    source: str | None = None
    target: str | None = None
    state: str | None = None
    message: str | None = None
    step: int | None = None

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"time": self.time, "kind": self.kind, "instance": self.path}
        for key in ("name", "source", "target", "state", "message", "step"):
            value = getattr(self, key)
            if value is not None:
                data["from" if key == "source" else "to" if key == "target" else key] = value
        return data


@dataclass(frozen=True, slots=True)
class Notification:
    """A program error the interpreter ignored, or a warning: never a stop.

    `kind` is one of `NotificationKind`; `path` is the instance where it happened; `line`
    and `column` point into the `.lrp` source; `time` is interpreter time in ms.
    """

    kind: str
    message: str
    path: str
    line: int | None
    column: int | None
    time: float
    severity: str = "error"

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": self.time, "kind": "notification", "notification": self.kind,
            "severity": self.severity, "instance": self.path, "message": self.message,
            "line": self.line, "column": self.column,
        }

    def render(self, filename: str = "<program>") -> str:
        where = f"{filename}:{self.line}:{self.column}" if self.line else filename
        inside = f" [instance {self.path}]" if self.path else ""
        return f"{where}: {self.severity}: {self.message}{inside}"


class NotificationKind:
    """The kinds of notification; those the checker also finds share its `Codes`."""

    MISSING_EVENT = Codes.MISSING_EVENT
    MISSING_STATE = Codes.MISSING_STATE
    MISSING_MACHINE = Codes.MISSING_MACHINE
    MISSING_VARIABLE = Codes.MISSING_VARIABLE
    UNKNOWN_NAME = "unknown-name"
    EXCEPTION = "exception"
    NOT_BOOLEAN = "not-boolean"
    BAD_TIMEOUT = "bad-timeout"
    SLOW_BLOCK = "slow-block"
    INTERRUPTED = "interrupted"
    BREAKPOINT_DROPPED = "breakpoint-dropped"
    DUPLICATE_SPAWN = Codes.DUPLICATE_SPAWN
    RECURSIVE_SPAWN = "recursive-spawn"
    SUBSCRIBER = "subscriber-error"


@dataclass(frozen=True, slots=True)
class UpdateResult:
    """What a live update did: applied or not, restarted or not and why, and the elements
    added, removed and changed (as strings such as ``state follower/looking``)."""

    applied: bool
    restarted: bool
    reason: str | None
    error: LRPSyntaxError | None
    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()
    changed: tuple[str, ...] = ()
    time: float = 0.0
    kind: str = field(default="update", init=False)

    def summary(self) -> str:
        """One line for a terminal."""
        if not self.applied:
            problem = self.error.diagnostic.headline() if self.error else self.reason
            return f"update not applied: {problem}"
        parts = [f"+{len(self.added)} -{len(self.removed)} ~{len(self.changed)}"]
        if not (self.added or self.removed or self.changed):
            parts = ["no change"]
        if self.restarted:
            parts.append(f"restarted: {self.reason}")
        else:
            parts.append("continued")
        return "update applied: " + ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": self.time, "kind": "update", "applied": self.applied,
            "restarted": self.restarted, "reason": self.reason,
            "error": str(self.error.diagnostic.headline()) if self.error else None,
            "added": list(self.added), "removed": list(self.removed),
            "changed": list(self.changed),
        }


@dataclass(frozen=True, slots=True)
class StepRecord:
    """What one interpretation step did, in order."""

    index: int
    time: float
    records: tuple[Record | Notification, ...]

    @property
    def fired(self) -> tuple[Record, ...]:
        return tuple(r for r in self.records if isinstance(r, Record) and r.kind == "transition")
