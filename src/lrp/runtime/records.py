"""Records of what happened: transitions, entries, exits, notifications and updates.

The trace, the UI and the tests all read these. Each has a `kind` and a JSON-ready
`to_dict()`; subscribers receive them as they happen.
"""

from __future__ import annotations

import json
from dataclasses import FrozenInstanceError, dataclass, field
from json.encoder import encode_basestring_ascii
from typing import Any

from ..language.errors import Codes, LRPSyntaxError

_FIELDS = ("kind", "time", "path", "name", "source", "target", "state", "message", "step")


class _RecordSlots:
    """A `Record`'s slots, still writable: each record is filled in as one of these, then
    becomes a `Record` (the same layout). Records are made several times a step, and
    filling the slots of a class that forbids assignment (through `object.__setattr__` or
    the slots' descriptors, as a frozen dataclass does) costs as much again as the rest."""

    __slots__ = _FIELDS

    kind: str
    time: float
    path: str
    name: str | None
    source: str | None
    target: str | None
    state: str | None
    message: str | None
    step: int | None


class Record(_RecordSlots):
    """A transition fired, or a state entered or exited, in instance `path` at `time` (ms).

    For ``transition``: `name` is its label, `source` and `target` the states. For ``enter``
    and ``exit``: `state` is the state. ``restart`` and ``start`` say why in `message`. For
    ``breakpoint`` (the run paused at the end of step `step`): `name` is the breakpoint,
    `message` what hit it.

    Immutable, compared and hashed by its fields, like a frozen dataclass (assigning a field
    raises `dataclasses.FrozenInstanceError`); only cheaper to make.
    """

    __slots__ = ()
    __match_args__ = ("kind", "time", "path", "name", "source", "target", "state", "message",
                      "step")

    def __new__(cls, kind: str, time: float, path: str, name: str | None = None,
                source: str | None = None, target: str | None = None,
                state: str | None = None, message: str | None = None,
                step: int | None = None) -> Record:
        record: Any = _make(_RecordSlots)
        record.kind = kind
        record.time = time
        record.path = path
        record.name = name
        record.source = source
        record.target = target
        record.state = state
        record.message = message
        record.step = step
        record.__class__ = cls  # from now on, frozen
        made: Record = record
        return made

    def __setattr__(self, name: str, value: object) -> None:
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    def _fields(self) -> tuple[Any, ...]:
        return (self.kind, self.time, self.path, self.name, self.source, self.target,
                self.state, self.message, self.step)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        assert isinstance(other, Record)
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def __repr__(self) -> str:
        shown = ", ".join(f"{name}={value!r}" for name, value in zip(_FIELDS, self._fields(),
                                                                    strict=True))
        return f"{type(self).__qualname__}({shown})"

    def __reduce__(self) -> tuple[type[Record], tuple[Any, ...]]:
        return (type(self), self._fields())  # copies and pickles: made again by `__new__`

    def to_dict(self) -> dict[str, Any]:
        data: dict[str, Any] = {"time": self.time, "kind": self.kind, "instance": self.path}
        # the fields that are set, in this order (one record each for --trace and --record)
        if self.name is not None:
            data["name"] = self.name
        if self.source is not None:
            data["from"] = self.source
        if self.target is not None:
            data["to"] = self.target
        if self.state is not None:
            data["state"] = self.state
        if self.message is not None:
            data["message"] = self.message
        if self.step is not None:
            data["step"] = self.step
        return data

    def to_json(self) -> str:
        """``json.dumps(self.to_dict(), default=repr)``, the same text, written out for the
        plain field types the interpreter gives (a trace writes one per record, and the
        general encoder costs more than the step that made the record)."""
        time, step = self.time, self.step
        if (type(time) is not float or time - time != 0.0) and type(time) is not int or \
                step is not None and type(step) is not int:
            return _dumps(self.to_dict(), default=repr)
        try:
            text = (f'{{"time": {time!r}, "kind": {_string(self.kind)}, '
                    f'"instance": {_string(self.path)}')
            if self.name is not None:
                text += f', "name": {_string(self.name)}'
            if self.source is not None:
                text += f', "from": {_string(self.source)}'
            if self.target is not None:
                text += f', "to": {_string(self.target)}'
            if self.state is not None:
                text += f', "state": {_string(self.state)}'
            if self.message is not None:
                text += f', "message": {_string(self.message)}'
        except TypeError:  # a field that is not a string
            return _dumps(self.to_dict(), default=repr)
        return text + (f', "step": {step!r}}}' if step is not None else "}")


_make = object.__new__
_string = encode_basestring_ascii  # what json.dumps writes a string as (ensure_ascii)
_dumps = json.dumps


# `Record(...)` made by a function: what a step makes most (a transition's records). Calling
# a class whose `__new__` is Python code packs the arguments into a tuple and the keywords
# into a dict, then unpacks them again; a function called with positional arguments does
# neither (about 3,000 instructions a record instead of 5,000).

def state_record(kind: str, time: float, path: str, state: str) -> Record:
    """``Record(kind, time, path, state=state)`` (``enter``, ``exit``, ``spawn``)."""
    record: Any = _make(_RecordSlots)
    record.kind = kind
    record.time = time
    record.path = path
    record.name = record.source = record.target = record.message = record.step = None
    record.state = state
    record.__class__ = Record
    made: Record = record
    return made


def transition_record(time: float, path: str, name: str, source: str, target: str) -> Record:
    """``Record("transition", time, path, name=name, source=source, target=target)``."""
    record: Any = _make(_RecordSlots)
    record.kind = "transition"
    record.time = time
    record.path = path
    record.name = name
    record.source = source
    record.target = target
    record.state = record.message = record.step = None
    record.__class__ = Record
    made: Record = record
    return made


@dataclass(frozen=True, slots=True)
class Notification:
    """A program error the interpreter ignored, or a warning: never a stop.

    `kind` is one of `NotificationKind`; `path` is the instance where it happened; `line`
    and `column` point into the `.lrp` source, which is the program's file or, for a problem
    in an imported module, `file`; `time` is interpreter time in ms.
    """

    kind: str
    message: str
    path: str
    line: int | None
    column: int | None
    time: float
    severity: str = "error"
    file: str | None = None

    def to_dict(self) -> dict[str, Any]:
        data = {
            "time": self.time, "kind": "notification", "notification": self.kind,
            "severity": self.severity, "instance": self.path, "message": self.message,
            "line": self.line, "column": self.column,
        }
        if self.file is not None:
            data["file"] = self.file
        return data

    def render(self, filename: str = "<program>") -> str:
        filename = self.file or filename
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
    PYTHON_WARNING = Codes.PYTHON_WARNING  # Python's compile warning in a block
    INSTANCE_STOPPED = "instance-stopped"  # a live update left an instance nothing to run


@dataclass(frozen=True, slots=True)
class UpdateResult:
    """What a live update did: applied or not; the elements added, removed and changed (as
    strings such as ``state follower/looking``); the renames it recognised, as
    ``(kind, old path, new path)``; and the restarts it made, as ``(instance path, action,
    reason)`` with action ``program`` (the whole program: the `paper` policy),
    ``restarted``, ``reentered`` or ``stopped``."""

    applied: bool
    error: LRPSyntaxError | None = None
    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()
    changed: tuple[str, ...] = ()
    renamed: list[tuple[str, str, str]] = field(default_factory=list)
    restarts: list[tuple[str, str, str]] = field(default_factory=list)
    time: float = 0.0
    kind: str = field(default="update", init=False)

    @property
    def restarted(self) -> bool:
        """Whether anything restarted (the program, or an instance or state of it)."""
        return bool(self.restarts)

    @property
    def reason(self) -> str | None:
        """Why it restarted (every restart's reason, joined by ``; ``), or why it was not
        applied; None when it continued."""
        if not self.applied:
            return "syntax error"
        if not self.restarts:
            return None
        return "; ".join(reason for _, _, reason in self.restarts)

    def summary(self) -> str:
        """One line for a terminal."""
        if not self.applied:
            problem = self.error.diagnostic.headline() if self.error else self.reason
            return f"update not applied: {problem}"
        parts = [f"+{len(self.added)} -{len(self.removed)} ~{len(self.changed)}"]
        if not (self.added or self.removed or self.changed):
            parts = ["no change"]
        parts += [f"renamed {kind} {old} -> {new}" for kind, old, new in self.renamed]
        for path, action, reason in self.restarts:
            parts.append(f"restarted: {reason}" if action == "program"
                         else f"{action} {path}: {reason}")
        if not self.restarts:
            parts.append("continued")
        return "update applied: " + ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": self.time, "kind": "update", "applied": self.applied,
            "restarted": self.restarted, "reason": self.reason,
            "error": str(self.error.diagnostic.headline()) if self.error else None,
            "added": list(self.added), "removed": list(self.removed),
            "changed": list(self.changed),
            "renamed": [list(entry) for entry in self.renamed],
            "restarts": [
                {"instance": path, "action": action, "reason": reason}
                for path, action, reason in self.restarts
            ],
        }


class StepRecord:
    """What one interpretation step did, in order: `index` is the step's number, `time` the
    interpreter time (ms) at its end, `records` its records and notifications.

    Immutable like the other records, but a slotted class with read-only fields rather than
    a frozen dataclass: one is made per step, and a frozen dataclass costs three times as
    much to make."""

    __slots__ = ("_index", "_time", "_records")

    def __init__(self, index: int, time: float,
                 records: tuple[Record | Notification, ...]) -> None:
        self._index = index
        self._time = time
        self._records = records

    @property
    def index(self) -> int:
        return self._index

    @property
    def time(self) -> float:
        return self._time

    @property
    def records(self) -> tuple[Record | Notification, ...]:
        return self._records

    @property
    def fired(self) -> tuple[Record, ...]:
        return tuple(r for r in self._records
                     if isinstance(r, Record) and r.kind == "transition")

    def _fields(self) -> tuple[int, float, tuple[Record | Notification, ...]]:
        return (self._index, self._time, self._records)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StepRecord):
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def __repr__(self) -> str:
        return (f"StepRecord(index={self._index!r}, time={self._time!r}, "
                f"records={self._records!r})")
