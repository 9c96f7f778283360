"""Who hears what happens in a run: subscribers, and the notification list with its dedupe.

E4: a notification is reported once per (program element, kind), whichever instance hit
it, until the program changes or the element succeeds again. Elements are identified by
their `Span` (the site). "Succeeds again" means: every instance that failed there has since
succeeded, so one failing instance next to a healthy one of the same machine does not
flood. Slow-block warnings stay reported until the program changes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..language.errors import Span
from .records import Notification, NotificationKind, Record, UpdateResult
from .values import describe_exception, short_repr

Observer = Callable[[Any], None]
MAX_NOTIFICATIONS = 1000
_SLOW = NotificationKind.SLOW_BLOCK


class Notices:
    """The subscribers and notifications of one interpreter.

    `step_records`, while a step runs, collects every record and notification of that step.
    The subscriber list is replaced, never mutated, so emitting needs no lock.
    """

    def __init__(self, now: Callable[[], float]) -> None:
        self._now = now
        self._observers: tuple[Observer, ...] = ()
        self.reported: dict[object, set[str]] = {}  # site -> kinds; read-only outside
        self._failing: dict[object, set[str]] = {}
        self.notifications: list[Notification] = []
        self.step_records: list[Record | Notification] | None = None

    def subscribe(self, callback: Observer) -> Callable[[], None]:
        self._observers = (*self._observers, callback)

        def unsubscribe() -> None:
            self._observers = tuple(o for o in self._observers if o is not callback)

        return unsubscribe

    def emit(self, record: Record | Notification | UpdateResult) -> None:
        if self.step_records is not None and not isinstance(record, UpdateResult):
            self.step_records.append(record)
        for observer in self._observers:
            try:
                observer(record)
            except Exception as error:  # an observer's bug must not stop the robot
                if not isinstance(record, Notification):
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
