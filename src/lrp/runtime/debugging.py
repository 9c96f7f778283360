"""Debugging a run: breakpoint hits, interrupting a runaway block, the block timeout.

A mixin of `Interpreter`, apart because it is a concept of its own: `breakpoints.py` holds
the breakpoints and notices hits; `interrupts.py` delivers an interrupt into the block that
runs; `watchdog.py` calls `interrupt` for blocks busy longer than `block_timeout_ms`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ..language.syntax import Program
from .breakpoint_moves import follow_renames
from .breakpoints import Breakpoints
from .evaluator import Evaluator
from .interrupts import RunningBlock
from .notices import Notices
from .records import NotificationKind, Record
from .time_control import TimeControl, milliseconds
from .version import ProgramVersion


class Debugging:
    """`breakpoints` hits, `interrupt()`, `running_block()` and `block_timeout_ms`."""

    breakpoints: Breakpoints
    step_count: int
    update_policy: str
    _version: ProgramVersion
    _evaluator: Evaluator
    _notices: Notices
    _times: TimeControl
    _unwatch: Callable[[], None] | None
    _block_timeout_ms: float | None

    @property
    def program(self) -> Program:
        raise NotImplementedError  # the Interpreter's

    def time(self) -> float:
        raise NotImplementedError  # the Interpreter's

    def _emit(self, record: Record) -> None:
        raise NotImplementedError  # the Interpreter's

    # -- breakpoints (`self.breakpoints`) -------------------------------------------------

    def _break(self) -> None:
        """Breakpoints were hit: one `breakpoint` record each, then pause (see
        breakpoints.py); `resume()` and `step()` go on."""
        for hit in self.breakpoints.take():
            self._emit(Record("breakpoint", self.time(), hit.path, name=str(hit.breakpoint),
                              message=hit.what, step=self.step_count))
        self._times.pause()

    def _drop_breakpoints(self, old: ProgramVersion | None = None,
                          renamed: Sequence[tuple[str, str, str]] = ()) -> None:
        """After an update from `old`: move breakpoints the update's renames moved (policy
        ``local``), then drop, with a notification each, those the program cannot hit."""
        if old is not None and self.update_policy == "local" and len(self.breakpoints):
            moves = follow_renames(self.breakpoints, old, self._version, renamed)
            if moves:
                self.breakpoints.move(moves)
        for breakpoint, why in self.breakpoints.revalidate(self.program):
            self._notices.notify(
                NotificationKind.BREAKPOINT_DROPPED, f"breakpoint {breakpoint} dropped: {why}",
                "", ("breakpoint", str(breakpoint)), severity="warning", repeat=True,
            )

    # -- runaway blocks ------------------------------------------------------------------

    def interrupt(self, reason: str = "interrupt requested") -> RunningBlock | None:
        """From any thread: make the block running now fail (E2), reported as an
        `interrupted` notification naming the block and its line; the program goes on.

        Returns the block interrupted, or None when no block was running. Never waits for
        the step. Code blocked inside C (`time.sleep`) is interrupted only when it returns
        to Python; see docs/debugging.md.
        """
        return self._evaluator.guard.interrupt(reason)

    @property
    def block_timeout_ms(self) -> float | None:
        """A block busy longer than this (ms, `lrp.sleep` not counted) is interrupted by
        the watchdog; None (the default) turns that off. May be changed at any time."""
        return self._block_timeout_ms

    @block_timeout_ms.setter
    def block_timeout_ms(self, value: float | None) -> None:
        limit = None if value is None else milliseconds("block_timeout_ms", value)
        if limit == 0:
            raise ValueError("block_timeout_ms must be more than 0 ms (None turns it off)")
        if self._unwatch is not None:
            self._unwatch()
            self._unwatch = None
        self._block_timeout_ms = limit
        if limit is not None:
            from .watchdog import WATCHDOG

            self._unwatch = WATCHDOG.watch(self._evaluator, limit, self._overran)

    def _overran(self, block: RunningBlock, busy_ms: float) -> None:
        """The watchdog's action (on its thread): interrupt the block that overran."""
        self.interrupt(f"it ran for {busy_ms:.0f} ms, longer than the block timeout "
                       f"({self._block_timeout_ms:g} ms)")

    def watch_blocks(self, limit_ms: float,
                     action: Callable[[RunningBlock, float], object]) -> Callable[[], None]:
        """Have the process's watchdog call `action(block, busy_ms)`, on its thread, while
        a block of this interpreter is still busy after `limit_ms` (and after each further
        `limit_ms`); `lrp.sleep` does not count. The watchdog holds `action` weakly: keep a
        reference to it. Returns the function that stops the watching."""
        from .watchdog import WATCHDOG

        return WATCHDOG.watch(self._evaluator, milliseconds("limit_ms", limit_ms), action)

    def running_block(self) -> RunningBlock | None:
        """The block running now (`where`, `path`, `line`, `started` on the timer), or None."""
        return self._evaluator.guard.running
