"""How a run stops on a signal: SIGINT (Ctrl-C) and SIGTERM (``timeout``, ``docker stop``,
systemd) alike, and nothing interrupts the shutdown that follows.

While `StopSignals` is installed, the first SIGINT or SIGTERM raises `Stop` (a
KeyboardInterrupt) on the main thread, where the run loop is; from then on, and once the run
has begun shutting down for any reason (`shutting_down`), further signals only print a note,
so the trace, the plot and the summary are always finished. SIGKILL and Ctrl-\\ (SIGQUIT)
still end the process at once.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Callable
from types import FrameType, TracebackType
from typing import Any

#: What the summary says a signal did.
REASONS = {signal.SIGINT: "interrupted (Ctrl-C)", signal.SIGTERM: "terminated (SIGTERM)"}


_owned = False


def own_process() -> None:
    """The command line owns this process (the ``lrp`` script, ``python -m lrp``): once a
    run has shut down, its handlers stay until the process exits, so a late signal cannot
    turn a finished run into ``Aborted!``. In-process callers (tests) get theirs back."""
    global _owned
    _owned = True


def ignore_from_now_on() -> None:
    """The process is about to exit with its status decided: ignore SIGINT and SIGTERM
    (Python's finalisation would otherwise restore their defaults, and a late SIGTERM would
    end the process as "killed" after a clean shutdown)."""
    for number in REASONS:
        signal.signal(number, signal.SIG_IGN)


class Stop(KeyboardInterrupt):
    """The run was asked to stop by a signal; `reason` is what the summary says."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def stop_reason(interrupt: KeyboardInterrupt) -> str:
    """What the summary says for an interrupt, whether or not it came from `StopSignals`."""
    return interrupt.reason if isinstance(interrupt, Stop) else REASONS[signal.SIGINT]


class StopSignals:
    """A context manager: SIGINT and SIGTERM stop the run once, then only the shutdown runs.

    Installed only on the main thread (the only one Python delivers signals to); elsewhere
    it does nothing and a KeyboardInterrupt behaves as usual.
    """

    def __init__(self) -> None:
        self.stopping = False
        self.ignored = 0  # signals that arrived during the shutdown
        # Called on the main thread just before the stopping signal raises `Stop`, in the
        # middle of whatever runs (a block, say): the moment to note what was running.
        self.on_stop: Callable[[], None] | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for number in REASONS:
                self._previous[number] = signal.signal(number, self._handle)
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.stopping = True
        if _owned:
            return
        for number, previous in self._previous.items():
            signal.signal(number, previous)
        self._previous.clear()

    def shutting_down(self) -> None:
        """From now on a signal no longer stops anything: the shutdown must finish."""
        self.stopping = True

    def _handle(self, number: int, frame: FrameType | None) -> None:
        if self.stopping:
            self.ignored += 1
            name = signal.Signals(number).name
            # os.write, not print: the handler may run while the main thread is printing.
            _note(f"{name} received: still finishing the run (trace, plot, summary); "
                  "please wait\n")
            return
        self.stopping = True
        if self.on_stop is not None:
            self.on_stop()
        raise Stop(REASONS.get(signal.Signals(number), f"stopped by signal {number}"))


def _note(text: str) -> None:
    try:
        os.write(2, text.encode("utf-8", "replace"))
    except OSError:
        pass  # stderr is gone: the note is only a courtesy
