"""Stopping a runaway block from another thread: the "block running" window and its guard.

`Interpreter.interrupt()` makes the block that runs now fail by delivering an asynchronous
`BlockInterrupted` into the interpreter's thread (CPython's `PyThreadState_SetAsyncExc`).
Such an exception is raised at the next bytecode boundary the thread reaches, so two races
have to be closed, and `BlockGuard` closes both with one small lock:

- delivery happens only while a block's window is open (the evaluator opens it just before
  the block's code runs and closes it just after), checked and delivered under the lock;
- a delivery that has not been raised yet when the window closes is cancelled, under the
  same lock, so it can never surface outside the block (in the interpreter, or in the next
  block). An interrupt that arrives while the window is closing still counts for the block.

Opening and closing cost no lock when no interrupt is under way: an interrupter raises
`pending` before it looks at the window, and the closer empties the window before it looks
at `pending`, so either the interrupter sees the window closed or the closer sees the flag
and settles it under the lock.

Code blocked inside C (`time.sleep`, a socket read) gets the exception only when it returns
to Python; a block that catches `BaseException` can swallow it, and so does Python itself when
the exception is raised inside a finalizer (`__del__`) or a garbage collector callback that
runs in the block. Such an interrupt is not lost: the block's window stays open, and the
interrupt can be delivered again (`BlockGuard.interrupt`; the watchdog does so after each
further timeout, at once when Python swallowed it). Delivering again is safe only once the
first exception is gone, never while it still travels out of the block (a second one could
then surface in the evaluator's own code, outside the block): each delivered exception
registers itself with its guard as it is made (`BlockInterrupted.__init__`, which Python calls
when it raises it), so the guard delivers again only after that exception has been freed.
Python reports a swallowed one to `sys.unraisablehook` ("Exception ignored in ..."): a filter
that this module puts in front of the hook when it first delivers one takes ours out (the
block is interrupted all the same) and passes every other on.
"""

from __future__ import annotations

import ctypes
import sys
import threading
import weakref
from collections.abc import Callable
from typing import Any, NamedTuple


class BlockInterrupted(BaseException):
    """Raised inside a block by `Interpreter.interrupt()`.

    A `BaseException`, so a block's own `except Exception:` does not swallow it.
    """

    def __init__(self, *args: object) -> None:
        super().__init__(*args)
        # Python makes the instance of a delivered interrupt as it raises it: the guard of
        # this thread's open window, if one was delivered to it, notes it (see the module).
        guard = _delivered.get(threading.get_ident())
        if guard is not None and guard._raised is None:
            guard._raised = weakref.ref(self)


#: The guard each thread has an interrupt delivered to, until its window is settled.
_delivered: dict[int, BlockGuard] = {}


class _Unraisable:
    """`sys.unraisablehook` with a `BlockInterrupted` taken out: one that Python swallowed
    in a finalizer or a gc callback run inside a block. Its guard is told (`lost`), so the
    watchdog delivers it again at its next look; any other goes on to the hook before."""

    def __init__(self, previous: Callable[[Any], object]) -> None:
        self.previous = previous

    def __call__(self, unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, BlockInterrupted) or (
                isinstance(unraisable.exc_type, type)
                and issubclass(unraisable.exc_type, BlockInterrupted)):
            guard = _delivered.get(threading.get_ident())
            if guard is not None:
                guard.lost = True
            return
        self.previous(unraisable)


_hooking = threading.Lock()


def _filter_unraisable() -> None:
    """Put `_Unraisable` in front of the process's unraisable hook, unless it is there
    (whoever replaced the hook since, a test runner among them, gets it in front again)."""
    with _hooking:
        hook = sys.unraisablehook
        if not isinstance(hook, _Unraisable):
            sys.unraisablehook = _Unraisable(hook)


_set_async_exc = ctypes.pythonapi.PyThreadState_SetAsyncExc
_set_async_exc.argtypes = (ctypes.c_ulong, ctypes.c_void_p)  # the exception, or NULL
_set_async_exc.restype = ctypes.c_int


def _deliver(thread: int, exception: type[BaseException] | None) -> None:
    """Set (or, with None, cancel) the asynchronous exception pending in `thread`. The
    call holds the GIL; the exception class lives as long as this module."""
    _set_async_exc(thread, None if exception is None else id(exception))


class RunningBlock(NamedTuple):
    """The block running now: what it is (`where`), in which instance, its `.lrp` line and
    when it started (on the evaluator's timer, in seconds); `slept_ms` is the evaluator's
    total time in `lrp.sleep` when it started. Each run's is a distinct object."""

    where: str
    path: str
    line: int
    started: float
    thread: int
    slept_ms: float = 0.0
    column: int = 0  # of the block's ``[``


#: What the evaluator opens a window with: ((where, line, column), path, started), the
#: parts of a `RunningBlock` that differ from run to run, as a small plain tuple (one is
#: made per block run: the first part is made once per block, and the thread and the time
#: slept before are the guard's to give; the `RunningBlock` is made only when someone asks).
Run = tuple[tuple[str, int, int], str, float]


def _no_sleep(run: Run) -> float:
    return 0.0


class BlockGuard:
    """The window during which a block runs, and the only way into it from outside.

    The evaluator opens the window by setting `window` (when it is None: a block run inside
    another shares the outer window, see `open`) and closes it by setting it back to None
    and then, only if `pending` is set, calling `settle()`; `open` and `close` do the same
    for callers that need not count nanoseconds.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.window: Run | None = None  # the run of the block running now
        self._asked: tuple[Run, RunningBlock] | None = None  # the last `running` answer
        # An interrupter is looking, or has delivered: only it or `settle` (both under the
        # lock) set it back. Read by the evaluator, written only here.
        self.pending = False
        self._nested = 0  # blocks run inside the one whose window is open
        self.reason = ""  # why the pending or last interrupt was made
        # The exception of the delivered interrupt, once Python has made it (it is raised):
        # while it lives it may still be on its way out of the block.
        self._raised: weakref.ref[BlockInterrupted] | None = None
        #: Python swallowed the delivered interrupt (in a finalizer or a gc callback): the
        #: block goes on, and it may be delivered again at once.
        self.lost = False
        #: The thread the blocks run on now (set by whoever runs them, before the window).
        self.thread = threading.get_ident()
        #: The time slept (`RunningBlock.slept_ms`) when a run started (the evaluator's).
        self.slept_before: Callable[[Run], float] = _no_sleep

    @property
    def running(self) -> RunningBlock | None:
        """The block running now, or None; the same object for the whole of one run."""
        run = self.window
        if run is None:
            return None
        asked = self._asked
        if asked is None or asked[0] is not run:
            (where, line, column), path, started = run
            asked = self._asked = (run, RunningBlock(where, path, line, started, self.thread,
                                                     self.slept_before(run), column))
        return asked[1]

    def open(self, run: Run) -> bool:
        """The block starts, on its own thread (`thread`); False when it runs inside
        another block and shares its window."""
        if self.window is None:
            self.window = run
            return True
        self._nested += 1
        return False

    def close(self) -> bool:
        """The block is over (called on its thread): no interrupt can reach it any more.
        Returns True if one was delivered during the window (the caller treats the block as
        interrupted, whether the exception was raised in it or cancelled here before it
        could be)."""
        if self._nested:
            self._nested -= 1
            return False
        arrived = False
        while True:
            try:
                self.window = None
                return self.settle() or arrived
            except BlockInterrupted:  # raised just now, inside the window's edge
                arrived = True

    def settle(self) -> bool:
        """After the window was emptied: True if an interrupt was delivered in it (one not
        raised yet is cancelled, so it cannot surface later)."""
        if not self.pending:  # no interrupter can see the window open any more
            return False
        with self._lock:  # one is looking or has delivered: wait for it, then settle
            if self.pending:  # delivered in the window; raised or not, it counts
                self.pending = False
                _deliver(threading.get_ident(), None)  # if not raised yet: cancel it
                _delivered.pop(threading.get_ident(), None)
                self._raised, self.lost = None, False
                return True
        return False

    def interrupt(self, reason: str) -> RunningBlock | None:
        """Make the running block fail; returns it, or None when no block is running (or an
        interrupt of it is already on its way). An interrupt the block swallowed (a
        finalizer or a gc callback running in it, or its own ``except BaseException``) is
        delivered again, once its exception is gone (see the module)."""
        with self._lock:
            if self.pending:  # delivered to the window open now, which is not settled yet
                running = self.running
                raised = self._raised
                if running is None or raised is None or raised() is not None:
                    return None  # not raised yet, on its way out, or the window closes
                # swallowed: delivered again below (its guard is noted in `_delivered`)
            else:
                self.pending = True  # before looking: a closer that misses it was closed first
                running = self.running
                if running is None:
                    self.pending = False
                    return None
                _filter_unraisable()
                _delivered[running.thread] = self
            self.reason = reason
            self._raised, self.lost = None, False
            _deliver(running.thread, BlockInterrupted)
            return running
