"""What `lrp run` shows: a readable log on stderr and a JSON-lines trace, both fed by the
interpreter's records (`Record`, `Notification`, `UpdateResult`) through `subscribe`.

Each line is written and flushed as it comes, unless the output is batched (`batch()`, for a
run that never waits, whose output no terminal shows): lines are then gathered and written
together by a `Flusher`, every `FLUSH_EVERY_S` and when the batch ends. A batched line is
gathered without a lock (a deque's append is atomic; the writer takes the lines out one by
one, in order), since a ``--speed max`` run gathers one for most of its steps."""

from __future__ import annotations

import json
import re
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, Protocol, TextIO

from ..runtime import Notification, Record, UpdateResult
from ..runtime.notices import kinds_wanted
from .guard import describe_os_error, silence

QUIET, NORMAL, VERBOSE = 0, 1, 2

#: The record kinds the log prints at each verbosity (`Log.describe` says how).
SHOWN = {
    QUIET: frozenset({"restart", "breakpoint"}),
    NORMAL: frozenset({"restart", "breakpoint", "transition", "spawn", "stop"}),
    VERBOSE: frozenset({"restart", "breakpoint", "transition", "spawn", "stop", "enter",
                        "exit"}),
}

#: How often (s) a batched output is written out at the latest.
FLUSH_EVERY_S = 0.2

#: At most this many texts of lines (`Log`, a line per transition, spawn or stop of a
#: program) are remembered.
MAX_SAID = 4096

#: ``json.dumps(data, default=repr)``, without making an encoder for every line.
_encode = json.JSONEncoder(default=repr).encode


def stamp(time_ms: float) -> str:
    """``[   1.230 s]``: interpreter time at the start of a log line (``%`` rather than an
    f-string's format spec: the same text, for about two thirds of the instructions)."""
    return "[%8.3f s]" % (time_ms / 1000.0)


def _transition_line(record: Record) -> str:
    """``follower: moving -> looking (t-looking)``: a transition as the log shows it (its
    name only when it is not the default ``source->target``)."""
    source, target, name = record.source, record.target, record.name
    if name == f"{source}->{target}":
        return f"{record.path}: {source} -> {target}"
    return f"{record.path}: {source} -> {target} ({name})"


def _taken(pending: deque[str]) -> list[str]:
    """The lines gathered in `pending`, taken out in order (other threads may still be
    adding to it: what they add later stays for the next take)."""
    lines = []
    take = pending.popleft
    while True:
        try:
            lines.append(take())
        except IndexError:
            return lines


class _Lines:
    """An output of lines (`Log`, `Trace`): each is written as it comes (`_put`, under the
    lock), or, while batched, gathered without a lock and written by `flush`."""

    def __init__(self) -> None:
        self._lock = threading.Lock()  # the slow-block watchdog writes from its thread
        self._pending: deque[str] | None = None  # batched: the lines not written yet

    def _emit(self, line: str) -> None:
        """Write `line` (ending in a newline) now, or gather it when batched."""
        pending = self._pending
        if pending is not None:  # batched: gathered without a lock (see the module)
            pending.append(line)
            if self._pending is pending:
                return  # the next flush writes it
        self._emit_now(pending, line)

    def _emit_now(self, pending: deque[str] | None, line: str) -> None:
        """`_emit`'s end: write `line` now (`pending` None: not batched), or, when the batch
        it was gathered in (`pending`) ended meanwhile, maybe after its lines were written,
        the rest of that batch."""
        with self._lock:
            if pending is not None:
                self._write(pending)
            else:
                self._put(line)

    def batch(self, on: bool = True) -> None:
        """Gather lines from now on (written by `flush`); off: write what is gathered,
        then each line as it comes again."""
        with self._lock:
            pending, self._pending = self._pending, deque() if on else None
            if pending:
                self._write(pending)

    def flush(self) -> None:
        """Write the lines gathered so far (batched), in one write and one flush."""
        with self._lock:
            pending = self._pending
            if pending:
                self._write(pending)

    def _write(self, pending: deque[str]) -> None:  # with the lock held
        lines = _taken(pending)
        if lines:
            self._put("".join(lines))

    def _put(self, text: str) -> None:  # with the lock held
        raise NotImplementedError


def interactive(stream: TextIO) -> bool:
    """Whether `stream` is a terminal (someone reads it as it is written)."""
    try:
        return stream.isatty()
    except (OSError, ValueError, AttributeError):
        return False


class Log(_Lines):
    """Renders records for a terminal: transitions, spawns and stops (enters and exits too
    when verbose, only problems and updates when quiet), notifications in the compiler format
    ``file:line:col: error: message [instance path]``."""

    def __init__(self, stream: TextIO, filename: str, verbosity: int = NORMAL) -> None:
        self.stream = stream
        self.filename = filename
        self.verbosity = verbosity
        self.failed: OSError | None = None  # the stream could not be written: log no more
        # What a record's line says after its time stamp (" follower: a -> b\n"), by the
        # fields it is made of: a run prints the same few transitions, spawns and stops over
        # and over, and making the text costs more than a step. Bounded (`_said_again`).
        self._said: dict[tuple[Any, ...], str] = {}
        # The last time stamped and its stamp: a spawn or stop shares its transition's time.
        self._stamped_at: float | None = None
        self._stamp = ""
        super().__init__()

    @property
    def record_kinds(self) -> frozenset[str]:
        """The kinds of event this log prints (read when it is subscribed): the record kinds
        of its verbosity, notifications and updates."""
        return SHOWN[self.verbosity] | {"notification", "update"}

    def __call__(self, record: Any) -> None:
        if type(record) is Record:  # most records; most of those are not printed
            kind = record.kind
            if kind == "transition":
                # the line most runs print most: `write`'s work, without its checks, and
                # its text after the stamp made once
                key: tuple[Any, ...] = (record.path, record.name, record.source,
                                        record.target)
            elif kind == "spawn" or kind == "stop":
                key = (kind, record.path, record.state)
            else:
                if kind in SHOWN[self.verbosity]:
                    line = self.describe(record)
                    if line is not None:
                        self.write(f"{stamp(record.time)} {line}")
                return
            if self.verbosity == QUIET or self.failed is not None:
                return  # (transitions, spawns and stops are shown but when quiet)
            time = record.time
            if time != self._stamped_at or not time:  # (-0.0 and 0.0 stamp differently)
                self._stamp = stamp(time)
                self._stamped_at = time
            try:
                line = self._stamp + self._said[key]
            except KeyError:
                line = self._stamp + self._said_again(key, record)
            except TypeError:  # a field that is not hashable: a record made by hand
                line = f"{self._stamp} {self.describe(record)}\n"
            pending = self._pending  # `_emit(line)`, written out
            if pending is not None:
                pending.append(line)
                if self._pending is pending:
                    return
            self._emit_now(pending, line)
        elif isinstance(record, Notification):
            self.write(record.render(self.filename))
        elif isinstance(record, UpdateResult):
            self.update(record)
        elif isinstance(record, Record):
            line = self.describe(record)
            if line is not None:
                self.write(f"{stamp(record.time)} {line}")

    def _said_again(self, key: tuple[Any, ...], record: Record) -> str:
        """What `record` (a transition, spawn or stop) says after its stamp, remembered under
        `key` (forgetting all once there are `MAX_SAID`: a run's program has far fewer)."""
        said = self._said
        if len(said) >= MAX_SAID:
            said.clear()
        text = said[key] = f" {self.describe(record)}\n"
        return text

    def describe(self, record: Record) -> str | None:
        kind = record.kind
        if kind == "restart":
            return f"restart: {record.message}"
        if kind == "breakpoint":
            return f"breakpoint {record.name}: {record.message} (step {record.step}); paused"
        if self.verbosity == QUIET:
            return None
        if kind == "transition":
            return _transition_line(record)
        if kind == "spawn":
            return f"{record.path}: spawned in {record.state}"
        if kind == "stop":
            return f"{record.path}: stopped"
        if self.verbosity == VERBOSE and kind in ("enter", "exit"):
            return f"{record.path}: {kind} {record.state}"
        return None

    def update(self, result: UpdateResult) -> None:
        self.write(f"{stamp(result.time)} {result.summary()}")
        if result.error is not None:
            for line in str(result.error).splitlines()[1:]:
                self.write(line)
            self.write("    (still running the last good program)")
        for sign, names in (("+", result.added), ("-", result.removed), ("~", result.changed)):
            for name in names:
                self.write(f"    {sign} {name}")

    def write(self, line: str) -> None:
        if self.failed is not None:
            return
        self._emit(line + "\n")

    def _put(self, text: str) -> None:  # with the lock held
        if self.failed is not None:
            return
        try:
            self.stream.write(text)
            self.stream.flush()
        except OSError as error:  # stderr on a full disk or a closed pipe: the robot goes on
            self.failed = error
            if self.stream is sys.stderr:
                silence("stderr")


#: A printed line's severity: ``error: ...`` or ``file:line:col: warning: ...``.
SEVERITY = re.compile(r"(?:\S+:\d+:\d+: )?(error|warning):")


class Trace(_Lines):
    """One JSON object per record, one per line: the records' own `to_dict()`.

    If the stream fails (a full disk, a closed pipe), writing stops and `problem` says why:
    the robot keeps running.
    """

    def __init__(self, stream: TextIO, name: str = "-") -> None:
        self.stream = stream
        self.name = name
        self.problem: str | None = None
        super().__init__()

    def __call__(self, record: Any) -> None:
        if type(record) is Record:  # most of them: their own JSON text, written out
            self._line(record.to_json() + "\n")
            return
        to_dict = getattr(record, "to_dict", None)
        if to_dict is not None:
            self.write(to_dict())

    def message(self, time_ms: float, text: str) -> None:
        """A line `lrp run` printed besides the records (a watch problem, a backend error):
        ``{"time", "kind": "message", "severity", "message"}``."""
        found = SEVERITY.match(text)
        severity = found.group(1) if found is not None else "info"
        self.write({"time": time_ms, "kind": "message", "severity": severity,
                    "message": text})

    def prompt(self, time_ms: float, *, input: str | None, command: str, step: int,
               name: str | None = None, reply: str | None = None) -> None:
        """An answer typed at the ``--break`` prompt: ``{"time", "kind": "prompt", "input"
        (the line typed; null at the end of the input), "command" (continue, step, print,
        quit, unknown), "step", and "name" and "reply" for print}``."""
        data: dict[str, Any] = {"time": time_ms, "kind": "prompt", "input": input,
                                "command": command, "step": step}
        if name is not None:
            data["name"] = name
        if reply is not None:
            data["reply"] = reply
        self.write(data)

    def summary(self, time_ms: float, reason: str, items: list[tuple[str, str]]) -> None:
        """The summary that ends the run: ``{"time", "kind": "summary", "reason", "items"}``."""
        self.write({"time": time_ms, "kind": "summary", "reason": reason,
                    "items": dict(items)})

    def write(self, data: dict[str, Any]) -> None:
        self._line(_encode(data) + "\n")

    def _line(self, line: str) -> None:
        if self.problem is not None:
            return
        self._emit(line)

    def _put(self, text: str) -> None:  # with the lock held
        if self.problem is not None:
            return
        try:
            self.stream.write(text)
            self.stream.flush()
        except OSError as error:
            self.stopped(error)

    def stopped(self, error: OSError) -> None:
        """Writing failed with `error`: write no more, and say why in `problem`."""
        if self.problem is None:
            self.problem = (f"error: cannot write trace '{self.name}': "
                            f"{describe_os_error(error)}; the trace stopped there")
        if self.stream is sys.stdout:
            silence("stdout")

    def close(self) -> None:
        """Close the trace file (not stdout); a failure to write its end sets `problem`."""
        self.batch(False)
        try:
            if self.stream is sys.stdout:
                self.stream.flush()
            else:
                self.stream.close()
        except OSError as error:
            self.stopped(error)
            try:
                self.stream.close()
            except OSError:
                pass  # the data was already lost; nothing more to close


class Batched(Protocol):
    """An output that can gather its lines (`Log`, `Trace`)."""

    def batch(self, on: bool = True) -> None: ...

    def flush(self) -> None: ...


class Flusher:
    """Batches `outputs` while a run goes on: each is written out every `every_s` seconds
    (on a daemon thread of its own, so lines never wait for the next record) until `stop()`,
    which writes what is left and ends the batch."""

    def __init__(self, outputs: Sequence[Batched], every_s: float = FLUSH_EVERY_S) -> None:
        self.outputs = tuple(outputs)
        self.every_s = every_s
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="lrp-flush", daemon=True)

    def start(self) -> Flusher:
        for output in self.outputs:
            output.batch()
        self._thread.start()
        return self

    def _serve(self) -> None:
        while not self._stopped.wait(self.every_s):
            for output in self.outputs:
                output.flush()

    def stop(self) -> None:
        """Write out what is gathered and stop batching (once the thread has ended)."""
        self._stopped.set()
        if self._thread.is_alive():
            self._thread.join()
        for output in self.outputs:
            output.batch(False)


class InOrder:
    """Hands records to `observers` in the order they happen, also around a live update.

    The interpreter reports an update (`UpdateResult`, stamped with the time it was applied)
    after the records it caused (the spawns, entries and restarts of the new program);
    inside `holding()` records are kept back and delivered when it ends, the update first,
    so the log and the trace read in causal order with times that never go back.
    """

    def __init__(self, observers: list[Any]) -> None:
        self.observers = observers
        self._held: list[Any] | None = None

    @property
    def record_kinds(self) -> frozenset[str] | None:
        """The kinds of event any of its observers wants (None: all)."""
        return kinds_wanted(self.observers)

    def __call__(self, record: Any) -> None:
        if self._held is not None:
            self._held.append(record)
            return
        for observer in self.observers:
            observer(record)

    @contextmanager
    def holding(self) -> Iterator[None]:
        """Keep records back while the body runs (a live update), then deliver them."""
        if self._held is not None:  # already holding: the outer hold delivers
            yield
            return
        self._held = []
        try:
            yield
        finally:
            held, self._held = self._held, None
            updates = [r for r in held if isinstance(r, UpdateResult)]
            for record in updates + [r for r in held if not isinstance(r, UpdateResult)]:
                self(record)


class Tally:
    """Counts transitions and notices when a given state path becomes active (``--until``).

    A state becomes active by a transition to it or as the start state of a spawn (the
    record of either comes just before the state's entry), or, with live updates
    (`updates`: ``--watch``), also by an update that restarts or re-enters an instance:
    only then does the tally hear every entry (a run without one makes no entry records
    when nothing else hears them)."""

    def __init__(self, until: str | None = None, *, updates: bool = False) -> None:
        self.until = until
        self.updates = updates
        self.transitions = 0
        self.notifications = 0
        self.reached = False
        #: Called when `until` first becomes active (`make_runner` stops its runner there).
        self.on_reached: Callable[[], object] | None = None
        # the instance path and the state of `until` (a state entered is one record of many)
        path, _, state = (until or "").rpartition("/")
        self._until = (path, state) if until is not None else None

    @property
    def record_kinds(self) -> frozenset[str]:
        """What it counts: transitions and notifications (and, for ``--until``, spawns, and
        entries when there are live updates)."""
        if self._until is None:
            return frozenset({"transition", "notification"})
        return frozenset({"transition", "notification", "spawn"} |
                         ({"enter"} if self.updates else set()))

    def __call__(self, record: Any) -> None:
        if isinstance(record, Record):
            kind = record.kind
            until = self._until
            if kind == "transition":
                self.transitions += 1
                if until is not None and record.target == until[1] and \
                        record.path == until[0]:
                    self._reach()
            elif until is not None and (kind == "spawn" or kind == "enter") and \
                    record.state == until[1] and record.path == until[0]:
                self._reach()
        elif isinstance(record, Notification):
            self.notifications += 1

    def _reach(self) -> None:
        if not self.reached:
            self.reached = True
            if self.on_reached is not None:
                self.on_reached()
