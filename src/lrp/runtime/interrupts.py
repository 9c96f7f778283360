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
`_pending` before it looks at the window, and the closer empties the window before it looks
at `_pending`, so either the interrupter sees the window closed or the closer sees the flag
and settles it under the lock.

Code blocked inside C (`time.sleep`, a socket read) gets the exception only when it returns
to Python; a block that catches `BaseException` can swallow it.
"""

from __future__ import annotations

import ctypes
import threading
from typing import NamedTuple


class BlockInterrupted(BaseException):
    """Raised inside a block by `Interpreter.interrupt()`.

    A `BaseException`, so a block's own `except Exception:` does not swallow it.
    """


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


#: What the evaluator opens a window with: the fields of a `RunningBlock`, as a plain tuple
#: (one is made per block run, and a plain tuple is the cheapest to make; the `RunningBlock`
#: is made only when someone asks).
Run = tuple[str, str, int, float, int, float, int]


class BlockGuard:
    """The window during which a block runs, and the only way into it from outside."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._run: Run | None = None
        self._asked: tuple[Run, RunningBlock] | None = None  # the last `running` answer
        self._thread = 0
        self._pending = False  # an interrupter is looking, or has delivered: only it or
        self._depth = 0        # `close` (both under the lock) set it back
        self.reason = ""  # why the pending or last interrupt was made

    @property
    def running(self) -> RunningBlock | None:
        """The block running now, or None; the same object for the whole of one run."""
        run = self._run
        if run is None:
            return None
        asked = self._asked
        if asked is None or asked[0] is not run:
            asked = self._asked = (run, RunningBlock._make(run))
        return asked[1]

    def open(self, run: Run) -> None:
        """The block starts (on its own thread, whose ident is ``run[4]``). Nested blocks
        share the outer window."""
        self._depth += 1
        if self._depth == 1:
            self._thread = run[4]
            self._run = run

    def close(self) -> bool:
        """The block is over: no interrupt can reach it any more. Returns True if one was
        delivered during the window (the caller treats the block as interrupted, whether
        the exception was raised in it or cancelled here before it could be)."""
        arrived = False
        if self._depth > 1:
            self._depth -= 1
            return arrived
        while True:
            try:
                self._run = None
                self._depth = 0
                if not self._pending:  # no interrupter can see the window open any more
                    return arrived
                with self._lock:  # one is looking or has delivered: wait for it, settle
                    if self._pending:  # delivered in the window; raised or not, it counts
                        self._pending = False
                        arrived = True
                        _deliver(self._thread, None)  # if not raised yet: cancel it
                return arrived
            except BlockInterrupted:  # raised just now, inside the window's edge
                arrived = True

    def interrupt(self, reason: str) -> RunningBlock | None:
        """Make the running block fail; returns it, or None when no block is running (or an
        interrupt of it is already on its way)."""
        with self._lock:
            if self._pending:
                return None
            self._pending = True  # before looking: a closer that misses it was closed first
            running = self.running
            if running is None:
                self._pending = False
                return None
            self.reason = reason
            _deliver(running.thread, BlockInterrupted)
            return running
