"""Who hears what happens in a run: subscribers, and the notification list with its dedupe.

A subscriber may say which kinds of event it wants (`wants`, or a `record_kinds` attribute):
it then hears only those, and an event no subscriber wants costs no call at all.

E4: a notification is reported once per (program element, kind), whichever instance hit
it, until the program changes or the element succeeds again. Elements are identified by
their `Span` (the site). "Succeeds again" means: every instance that failed there has since
succeeded, so one failing instance next to a healthy one of the same machine does not
flood. Slow-block warnings stay reported until the program changes.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from types import FunctionType, MethodType
from typing import Any, TypeVar

from ..language.errors import Span
from .records import Notification, NotificationKind, Record, UpdateResult
from .values import describe_exception, short_repr

Observer = Callable[[Any], None]
MAX_NOTIFICATIONS = 1000
_SLOW = NotificationKind.SLOW_BLOCK

#: The kinds of event a subscriber can ask for: a `Record`'s `kind`, ``notification`` (any
#: `Notification`) and ``update`` (an `UpdateResult`).
EVENT_KINDS = ("transition", "enter", "exit", "spawn", "stop", "restart", "breakpoint",
               "notification", "update")

Subscriber = TypeVar("Subscriber", bound=Callable[..., Any])


def wants(*kinds: str) -> Callable[[Subscriber], Subscriber]:
    """Mark a subscriber (a function or method) as wanting only events of `kinds` (see
    `EVENT_KINDS`): ``@wants("transition", "notification")``. It sets the subscriber's
    `record_kinds`, which an object with `__call__` may also set itself; a subscriber
    without one hears everything."""
    unknown = set(kinds) - set(EVENT_KINDS)
    if unknown:
        raise ValueError(f"unknown event kinds {sorted(unknown)}: expected some of "
                         f"{', '.join(EVENT_KINDS)}")

    def mark(observer: Subscriber) -> Subscriber:
        setattr(observer, "record_kinds", frozenset(kinds))  # noqa: B010 (any callable)
        return observer

    return mark


def event_kind(event: object) -> str:
    """The kind a subscriber's `record_kinds` names `event` by (see `EVENT_KINDS`)."""
    if isinstance(event, Notification):
        return "notification"
    if isinstance(event, UpdateResult):
        return "update"
    return str(getattr(event, "kind", type(event).__name__))


def direct_call(observer: Observer) -> Observer:
    """What calling `observer` runs: for an object whose class defines `__call__` as a
    Python function (`Log`, `Tally`...), that method bound to it; the same call as
    ``observer(event)``, without going through the type's call slot (which looks the method
    up and packs its arguments again at every call, a few hundred instructions)."""
    if isinstance(observer, (FunctionType, MethodType)):
        return observer
    for klass in type(observer).__mro__:
        method = klass.__dict__.get("__call__")
        if method is not None:
            return MethodType(method, observer) if isinstance(method, FunctionType) \
                else observer
    return observer


def kinds_wanted(observers: Iterable[Any]) -> frozenset[str] | None:
    """The kinds wanted by any of `observers` (None: one of them wants every kind), for
    an object that hands events on to them."""
    wanted: set[str] = set()
    for observer in observers:
        kinds = getattr(observer, "record_kinds", None)
        if kinds is None:
            return None
        wanted.update(kinds)
    return frozenset(wanted)


class Notices:
    """The subscribers and notifications of one interpreter.

    `step_records`, while a step runs, collects every record and notification of that step.
    The subscriptions and the routes (for each kind, its subscribers in order) are replaced,
    never mutated, so emitting needs no lock.
    """

    def __init__(self, now: Callable[[], float]) -> None:
        self._now = now
        # (subscriber, its kinds, what calling it runs: `direct_call`)
        self._subscriptions: tuple[tuple[Observer, frozenset[str] | None, Observer], ...] = ()
        self._subscribing = threading.Lock()  # (un)subscribing may come from any thread
        self._routes: dict[str, tuple[Observer, ...]] = dict.fromkeys(EVENT_KINDS, ())
        self._subscribers: dict[int, Observer] = {}  # id of its direct call -> subscriber
        #: The kinds no subscriber hears: a record of one needs making only for a step's
        #: record (`step_records`), so the run need not build it at all.
        self.unheard: frozenset[str] = frozenset(EVENT_KINDS)
        self.reported: dict[object, set[str]] = {}  # site -> kinds; read-only outside
        self._failing: dict[object, set[str]] = {}
        self.notifications: list[Notification] = []
        self.step_records: list[Record | Notification] | None = None

    def subscribe(self, callback: Observer,
                  kinds: Iterable[str] | None = None) -> Callable[[], None]:
        """Have `callback` hear the events of `kinds` (by default its `record_kinds`; None:
        all) from now on; returns the function that unsubscribes it."""
        if kinds is None:
            kinds = getattr(callback, "record_kinds", None)
        subscription = (callback, None if kinds is None else frozenset(kinds),
                        direct_call(callback))
        with self._subscribing:
            self._subscriptions = (*self._subscriptions, subscription)
            self._reroute()

        def unsubscribe() -> None:
            with self._subscribing:
                self._subscriptions = tuple(s for s in self._subscriptions
                                            if s is not subscription)
                self._reroute()

        return unsubscribe

    def _reroute(self) -> None:
        routes = {kind: self._route(kind) for kind in EVENT_KINDS}
        self._subscribers = {id(call): callback for callback, _, call in self._subscriptions}
        self._routes = routes
        self.unheard = frozenset(kind for kind, observers in routes.items() if not observers)

    def heard(self, kind: str) -> bool:
        """Whether an event of `kind` now goes anywhere: to a subscriber, or into the
        record of the step that runs (`step_records`)."""
        return self.step_records is not None or kind not in self.unheard

    def _route(self, kind: str) -> tuple[Observer, ...]:
        return tuple(call for _, kinds, call in self._subscriptions
                     if kinds is None or kind in kinds)

    def emit(self, record: Record | Notification | UpdateResult) -> None:
        records = self.step_records
        if record.__class__ is Record:  # most events: no isinstance
            kind = record.kind
            if records is not None:
                records.append(record)
        else:
            kind = event_kind(record)
            if records is not None and not isinstance(record, UpdateResult):
                records.append(record)
        try:
            observers = self._routes[kind]
        except KeyError:  # a kind of its own (a subclass): those wanting all hear it
            observers = self._route(kind)
        for observer in observers:
            try:
                observer(record)
            except Exception as error:  # an observer's bug must not stop the robot
                if not isinstance(record, Notification):
                    observer = self._subscribers.get(id(observer), observer)  # as subscribed
                    self.notify(
                        NotificationKind.SUBSCRIBER,
                        f"subscriber {short_repr(observer)} raised {describe_exception(error)}",
                        "", ("subscriber", id(observer)),
                    )

    def notify(
        self, kind: str, message: str, path: str, site: object,
        line: int | None = None, column: int | None = None, severity: str = "error",
        *, repeat: bool = False, file: str | None = None,
    ) -> None:
        """Report a problem at `site` in instance `path`, unless already reported; a
        `repeat` one (the answer to a request, such as an interrupt) always is. The problem
        is in `file` (an imported module), or in the file of `site` when it is a span."""
        if file is None and isinstance(site, Span):
            file = site.file  # a module's element
        if repeat:
            self._add(Notification(kind, message, path, line, column, self._now(), severity,
                                   file))
            return
        if severity == "error":
            self._failing.setdefault(site, set()).add(path)
        kinds = self.reported.setdefault(site, set())
        if kind in kinds:
            return
        kinds.add(kind)
        self._add(Notification(kind, message, path, line, column, self._now(), severity, file))

    def _add(self, notification: Notification) -> None:
        self.notifications.append(notification)
        if len(self.notifications) > MAX_NOTIFICATIONS:
            del self.notifications[: len(self.notifications) - MAX_NOTIFICATIONS]
        self.emit(notification)

    def succeeded(self, site: object, path: str) -> None:
        """The element at `site` worked in instance `path`: once every instance that failed
        there has worked, its problems may be reported again (slowness stays)."""
        kinds = self.reported.get(site)
        if not kinds or (len(kinds) == 1 and _SLOW in kinds):
            return
        failing = self._failing.get(site)
        if failing:
            if path not in failing:
                return
            failing.discard(path)
            if failing:
                return
        if _SLOW in kinds:
            self.reported[site] = {_SLOW}
        else:
            del self.reported[site]

    def forget(self) -> None:
        """The program changed: every problem may be reported again."""
        self.reported.clear()
        self._failing.clear()
