"""The interpreter's lock: a step, an update, a restart or a query holds it.

A reentrant lock, as `threading.RLock` is, whose uncontended acquire and release are a
list's `pop` and `append` (one C call each, atomic under the GIL) instead of an RLock's
`acquire()` and `release()`: an RLock's acquire parses its arguments and takes its own
semaphore, several hundred instructions, and the interpreter's `tick()` takes the lock once
per step. `tick()` and `step()` take it through those two calls written out (`free`,
`owner`, `depth`, `waiting`, `hand_over`); everything else through `acquire`, `release` and
``with``. The free loop (`Interpreter.tick_until`) takes it once and keeps it from one step
to the next while `waiting` is 0, so a thread that waits is let in at the end of a step.

The lock is free while its one token is in `free`. Whoever pops it holds the lock and writes
its thread's id into `owner` (cleared before the token goes back); a holder that acquires it
again counts in `depth`. A thread that finds no token waits in line (`acquire`); a release
that sees someone waiting takes the token again for the first in line and makes it the
owner (`hand_over`), rather than leaving it for whoever pops next, so a loop that steps as
fast as it can (``lrp run --speed max``) cannot keep a change from another thread waiting
for ever: the change gets the lock at the end of the step that runs, as it would with an
RLock.

A signal (Ctrl-C, SIGTERM) or an asynchronous exception strikes where CPython checks for
one, and the call that pops the token is such a place: its exception comes with the token
already popped and no owner written. Every pop is therefore followed by `give_back` on any
exception but the IndexError of an empty list, and the owner is written before the next
such place. Once the owner is written, an exception leaves the lock held by that thread,
which may take it again, as an RLock acquired just before an exception is.
"""

from __future__ import annotations

import threading
from collections import deque
from threading import get_ident
from types import TracebackType

#: How long (s) a waiting thread sleeps before it looks at the token again by itself (it is
#: woken when the token is handed to it; this only bounds a wake-up that never comes).
RECHECK_S = 0.05


class StepLock:
    """A reentrant lock; see the module. `acquire(blocking=False)` never waits."""

    __slots__ = ("free", "owner", "depth", "waiting", "_changed", "_line")

    def __init__(self) -> None:
        #: The token, while no one holds the lock.
        self.free: list[bool] = [True]
        #: The id of the thread that holds the lock (0: none).
        self.owner = 0
        #: How many more times the holder acquired it (each needs its release).
        self.depth = 0
        #: How many threads wait for it (read by a release, so it hands the token over).
        self.waiting = 0
        self._changed = threading.Condition(threading.Lock())
        self._line: deque[int] = deque()  # the waiting threads, first come first

    def take(self, me: int) -> bool:
        """Pop the token if it is there and make `me` its owner (True); False if it is not
        there. (Outside the ``except`` clause, what follows a failed pop raises no exception
        "during the handling" of its IndexError.)"""
        try:
            self.free.pop()
        except IndexError:
            return False
        except BaseException:  # struck just after the pop (see the module): not taken
            self.free.append(True)
            raise
        self.owner = me
        return True

    def give_back(self) -> None:
        """The token was popped but the lock not held (an exception struck at the pop, see
        the module): put it back, and let in a thread that waits meanwhile."""
        self.owner = 0
        self.free.append(True)
        if self.waiting:
            self.hand_over()

    def acquire(self, blocking: bool = True) -> bool:
        """Take the lock (again, by its holder); without `blocking`, False if another
        thread holds it."""
        me = get_ident()
        if self.owner == me:
            self.depth += 1
            return True
        if not self.take(me):
            if not blocking:
                return False
            self.wait_for(me)
        return True

    def acquire_as(self, me: int) -> None:
        """`acquire()` for the thread `me` (the calling one), which found no token in
        `free`: its holder takes it again, any other thread waits in line."""
        if self.owner == me:
            self.depth += 1
            return
        if not self.take(me):
            self.wait_for(me)

    def wait_for(self, me: int) -> None:
        """Wait in line until a release makes `me` the owner or, first in line, `me` finds
        the token free and takes it."""
        changed = self._changed
        with changed:
            self.waiting += 1
            self._line.append(me)
            try:
                while True:
                    if self.owner == me:  # handed over by a release
                        return
                    if self._line[0] == me and self.take(me):
                        return
                    changed.wait(RECHECK_S)
            except BaseException:  # a signal while it waited: it does not get the lock
                if self.owner == me:  # handed over as the exception struck: the next one's
                    self.owner = 0
                    self.free.append(True)
                    changed.notify_all()
                raise
            finally:
                self._line.remove(me)
                self.waiting -= 1

    def release(self) -> None:
        """Give the lock up (its holder only; once per acquire)."""
        if self.owner != get_ident():
            raise RuntimeError("cannot release un-acquired lock")
        if self.depth:
            self.depth -= 1
            return
        self.owner = 0
        self.free.append(True)
        if self.waiting:
            self.hand_over()

    def hand_over(self) -> None:
        """After the token went back with threads waiting: take it for the first in line,
        as its owner (unless someone took it meanwhile), and wake the line."""
        changed = self._changed
        with changed:
            if self._line:
                if not self.take(self._line[0]):
                    return  # taken meanwhile: its holder's release hands it on
            changed.notify_all()

    def __enter__(self) -> bool:
        return self.acquire()

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.release()

    def __repr__(self) -> str:
        state = "unlocked" if self.free else f"locked by thread {self.owner}"
        return f"<StepLock {state}, {self.waiting} waiting>"
