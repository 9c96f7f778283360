"""The watchdog: one daemon thread per process that watches the blocks running now.

Every interpreter that asks for it (`Interpreter(block_timeout_ms=...)`, or any other limit
on how long a block may run) registers its evaluator with `WATCHDOG` together with a limit
and an action. The thread looks at each registered evaluator's running block every few ms;
when a block has been busy for longer than a limit, the limit's action is called once for
that run of the block, and again after each further limit if the block is still busy (on
the watchdog's thread: it must be quick and thread-safe, such as
`Interpreter.interrupt`), or at the next look if Python swallowed the interrupt in a
finalizer or a gc callback run inside the block (`BlockGuard.lost`). Busy time is the
block's real time less the time it spent in `lrp.sleep`, which never counts.

Entries hold their evaluator and action weakly: an interpreter that is dropped leaves the
watchdog by itself; the thread ends when nothing is watched.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .interrupts import RunningBlock

if TYPE_CHECKING:
    from .evaluator import Evaluator

Action = Callable[[RunningBlock, float], object]  # (the block, its busy ms so far)

#: The longest pause (s) between two looks; a limit is also looked at 10 times over its span.
PERIOD_S = 0.02


@dataclass(eq=False)
class _Entry:
    evaluator: weakref.ref[Evaluator]
    limit_ms: float
    action: weakref.ref[Action] | Callable[[], Action | None]
    handled: RunningBlock | None = field(default=None)
    next_ms: float = 0.0  # a block that swallowed the action gets it again after this


class Watchdog:
    """Watches running blocks for every registered evaluator (see the module docstring)."""

    def __init__(self, period_s: float = PERIOD_S) -> None:
        self.period_s = period_s
        self._lock = threading.Lock()
        self._entries: tuple[_Entry, ...] = ()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None

    def watch(self, evaluator: Evaluator, limit_ms: float, action: Action) -> Callable[[], None]:
        """Call `action(block, busy_ms)` when a block of `evaluator` is busy for more than
        `limit_ms`; a bound method is held weakly. Returns a function that stops it."""
        reference: weakref.ref[Action] | Callable[[], Action | None]
        if hasattr(action, "__self__") and hasattr(action, "__func__"):
            reference = weakref.WeakMethod(action)
        else:
            reference = weakref.ref(action)
        entry = _Entry(weakref.ref(evaluator), float(limit_ms), reference)
        with self._lock:
            self._entries = (*self._entries, entry)
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name="lrp-watchdog",
                                                daemon=True)
                self._thread.start()
        self._wake.set()

        def stop() -> None:
            with self._lock:
                self._entries = tuple(e for e in self._entries if e is not entry)

        return stop

    @property
    def watching(self) -> int:
        return len(self._entries)

    def _run(self) -> None:
        while True:
            with self._lock:
                if not self._entries:
                    self._thread = None
                    return
            entries = self._entries
            wait = self.period_s
            for entry in entries:
                wait = min(wait, self._look(entry))
            self._wake.wait(wait)
            self._wake.clear()

    def _look(self, entry: _Entry) -> float:
        """Look at one entry; how long until it needs looking at again (s)."""
        evaluator = entry.evaluator()
        action = entry.action()
        if evaluator is None or action is None:
            with self._lock:
                self._entries = tuple(e for e in self._entries if e is not entry)
            return self.period_s
        span = max(entry.limit_ms / 10000.0, 0.001)
        running = evaluator.guard.running
        if running is None:
            return span
        busy = evaluator.busy_ms(running)
        if running is not entry.handled:
            limit = entry.limit_ms
        elif evaluator.guard.lost:  # swallowed by Python, not by the block: again now
            limit = 0.0
        else:
            limit = entry.next_ms
        if busy > limit:
            entry.handled = running
            entry.next_ms = busy + entry.limit_ms
            action(running, busy)
        return span


WATCHDOG = Watchdog()
