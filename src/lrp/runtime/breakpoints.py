"""Breakpoints: stop the run at the end of a step in which something chosen happened.

Three kinds, each written as text the same way everywhere (API, `lrp run --break`, UIs):

- a state entered: ``follower/looking`` (``machine/state``, every instance of the machine)
  or an instance path such as ``follower/looking/lookalgo/lookleft`` (that instance only);
- a transition fired: its name, ``t-bumpturn``, or ``source->target``, ``looking->moving``
  (``*->target``: any transition into that state, a wildcard's among them);
- a notification of a kind: ``notification:exception``.

While there are breakpoints, the interpreter feeds the records that can hit one to
`Breakpoints.observe` (subscribed only then: a run without breakpoints needs no record for
them, and calls nothing per record); hits are kept until the end of the step, when the
interpreter emits one ``breakpoint`` record per hit and pauses. After a live update,
breakpoints follow the update's renames (`breakpoint_moves`); those whose target no longer
exists are dropped (the interpreter reports each with a notification).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from ..language.check import did_you_mean
from ..language.syntax import Program
from .notices import wants
from .records import Notification, NotificationKind, Record

STATE, TRANSITION, NOTIFICATION = "state", "transition", "notification"
NOTIFICATION_PREFIX = "notification:"


def notification_kinds() -> list[str]:
    return sorted(
        value for name, value in vars(NotificationKind).items()
        if name.isupper() and isinstance(value, str)
    )


@dataclass(frozen=True, slots=True)
class Breakpoint:
    """`kind` is ``state``, ``transition`` or ``notification``; `target` what it names."""

    kind: str
    target: str

    def __str__(self) -> str:
        return NOTIFICATION_PREFIX + self.target if self.kind == NOTIFICATION else self.target

    @classmethod
    def parse(cls, text: str) -> Breakpoint:
        """The breakpoint a text names (see the module docstring); ValueError if none."""
        spec = text.strip()
        if spec.startswith(NOTIFICATION_PREFIX):
            return cls(NOTIFICATION, spec[len(NOTIFICATION_PREFIX):].strip())
        if "->" in spec:
            source, _, target = spec.partition("->")
            return cls(TRANSITION, f"{source.strip()}->{target.strip()}")
        if "/" in spec:
            return cls(STATE, spec)
        if not spec:
            raise ValueError("an empty breakpoint: give a state (machine/state), a "
                             "transition (name or source->target) or notification:KIND")
        return cls(TRANSITION, spec)


@dataclass(frozen=True, slots=True)
class Hit:
    """A breakpoint hit by `record`, in instance `path`; `what` says it in words."""

    breakpoint: Breakpoint
    path: str
    what: str


def problem(program: Program, breakpoint: Breakpoint) -> str | None:
    """Why `breakpoint` can never be hit in `program`, or None."""
    target = breakpoint.target
    if breakpoint.kind == NOTIFICATION:
        kinds = notification_kinds()
        if target in kinds:
            return None
        return f"no notification kind '{target}'{did_you_mean(target, kinds)}"
    machines = list(program.all_machines())
    if breakpoint.kind == STATE:
        parts = target.split("/")
        if len(parts) % 2 or not all(parts):
            return (f"'{target}' is not a state path: expected machine/state, e.g. "
                    "follower/looking, or an instance path such as a/s/b/t")
        machine, state = parts[-2], parts[-1]
        owners = [m for m in machines if m.name == machine]
        if not owners:
            names = [m.name for m in machines]
            return f"no machine '{machine}' in the program{did_you_mean(machine, names)}"
        states = [s.name for m in owners for s in m.states]
        if state not in states:
            return f"machine '{machine}' has no state '{state}'{did_you_mean(state, states)}"
        return None
    transitions = [t for m in machines for t in m.transitions]
    if "->" in target:
        source, _, goal = target.partition("->")
        sources = (source, None, *(() if source != "*" else {t.source for t in transitions}))
        if any(t.source in sources and t.target == goal for t in transitions):
            return None
        arrows = [f"{t.source}->{t.target}" for t in transitions]
        return f"no transition {target}{did_you_mean(target, arrows)}"
    names = [t.name for t in transitions if t.name]
    if target in names:
        return None
    return f"no transition named '{target}'{did_you_mean(target, names)}"


class Breakpoints:
    """The breakpoints of one interpreter (`it.breakpoints`); safe to change from any
    thread: a change takes effect from the next record on."""

    def __init__(self, program: Callable[[], Program]) -> None:
        self._program = program
        self._subscribe: Callable[[Any], Callable[[], None]] | None = None
        self._unsubscribe: Callable[[], None] | None = None
        self._lock = threading.Lock()
        self._all: tuple[Breakpoint, ...] = ()
        self._states: frozenset[str] = frozenset()
        self._names: frozenset[str] = frozenset()
        self._kinds: frozenset[str] = frozenset()
        self.hits: list[Hit] = []  # this step's, taken by the interpreter at its end

    def attach(self, subscribe: Callable[[Any], Callable[[], None]]) -> None:
        """Have `observe` hear the run's records through `subscribe` (the interpreter's
        `Notices.subscribe`) whenever there are breakpoints, and only then."""
        with self._lock:
            self._subscribe = subscribe
            self._listen()

    # -- changing them --------------------------------------------------------------------

    def add(self, spec: str | Breakpoint) -> Breakpoint:
        """Add a breakpoint (text as in the module docstring, or a `Breakpoint`); ValueError
        when the program has no such state, transition or notification kind."""
        breakpoint = spec if isinstance(spec, Breakpoint) else Breakpoint.parse(spec)
        why = problem(self._program(), breakpoint)
        if why is not None:
            raise ValueError(f"breakpoint {breakpoint}: {why}")
        with self._lock:
            if breakpoint not in self._all:
                self._set((*self._all, breakpoint))
        return breakpoint

    def on_state(self, path: str) -> Breakpoint:
        return self.add(Breakpoint(STATE, path))

    def on_transition(self, name: str) -> Breakpoint:
        """`name` is a transition's name or ``source->target``."""
        return self.add(Breakpoint.parse(name) if "->" in name else Breakpoint(TRANSITION, name))

    def on_notification(self, kind: str) -> Breakpoint:
        return self.add(Breakpoint(NOTIFICATION, kind))

    def remove(self, spec: str | Breakpoint) -> None:
        """Remove one; KeyError naming those there are when it is not set."""
        breakpoint = spec if isinstance(spec, Breakpoint) else Breakpoint.parse(spec)
        with self._lock:
            if breakpoint not in self._all:
                there = ", ".join(map(str, self._all)) or "none"
                raise KeyError(f"no breakpoint {breakpoint} (breakpoints: {there})")
            self._set(tuple(b for b in self._all if b != breakpoint))

    def clear(self) -> None:
        with self._lock:
            self._set(())

    def move(self, moves: list[tuple[Breakpoint, Breakpoint]]) -> None:
        """Put each new breakpoint in the place of its old one (a rename moved it)."""
        with self._lock:
            new = dict(moves)
            moved: list[Breakpoint] = []
            for breakpoint in self._all:
                target = new.get(breakpoint, breakpoint)
                if target not in moved:
                    moved.append(target)
            self._set(tuple(moved))

    def revalidate(self, program: Program) -> list[tuple[Breakpoint, str]]:
        """Drop the breakpoints `program` cannot hit; returns them with the reason."""
        with self._lock:
            dropped = [(b, why) for b in self._all if (why := problem(program, b)) is not None]
            if dropped:
                gone = {b for b, _ in dropped}
                self._set(tuple(b for b in self._all if b not in gone))
        return dropped

    def _set(self, breakpoints: tuple[Breakpoint, ...]) -> None:
        self._all = breakpoints
        self._states = frozenset(b.target for b in breakpoints if b.kind == STATE)
        self._names = frozenset(b.target for b in breakpoints if b.kind == TRANSITION)
        self._kinds = frozenset(b.target for b in breakpoints if b.kind == NOTIFICATION)
        self._listen()

    def _listen(self) -> None:  # with the lock held
        """Subscribe `observe` while there are breakpoints, unsubscribe it once none is."""
        if self._subscribe is None:
            return
        if self._all and self._unsubscribe is None:
            self._unsubscribe = self._subscribe(self.observe)
        elif not self._all and self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None

    # -- reading them ---------------------------------------------------------------------

    def __iter__(self) -> Iterator[Breakpoint]:
        return iter(self._all)

    def __len__(self) -> int:
        return len(self._all)

    def __contains__(self, spec: object) -> bool:
        if isinstance(spec, str):
            spec = Breakpoint.parse(spec)
        return spec in self._all

    def __repr__(self) -> str:
        return f"<breakpoints: {', '.join(map(str, self._all)) or 'none'}>"

    # -- hitting them (on the interpreter's thread) ---------------------------------------

    @wants("enter", "transition", "notification")
    def observe(self, record: object) -> None:
        """A record the run produced: note the breakpoints it hits (only the kinds that
        can hit one are delivered)."""
        if not self._all:
            return
        if isinstance(record, Record):
            if record.kind == "enter" and self._states:
                full = f"{record.path}/{record.state}"
                short = f"{record.path.rpartition('/')[2]}/{record.state}"
                for target in (full, short) if full != short else (full,):
                    if target in self._states:
                        self.hits.append(Hit(Breakpoint(STATE, target), record.path,
                                             f"entered {full}"))
            elif record.kind == "transition" and self._names:
                arrow = f"{record.source}->{record.target}"
                label = record.name or arrow
                into = f"*->{record.target}"  # any transition into the target
                for name in dict.fromkeys((label, arrow, into)):
                    if name in self._names:
                        self.hits.append(Hit(Breakpoint(TRANSITION, name), record.path,
                                             f"transition {record.name} ({arrow}) in "
                                             f"{record.path}"))
        elif isinstance(record, Notification) and record.kind in self._kinds:
            self.hits.append(Hit(Breakpoint(NOTIFICATION, record.kind), record.path,
                                 f"notification {record.kind}: {record.message}"))

    def take(self) -> list[Hit]:
        hits, self.hits = self.hits, []
        return hits
