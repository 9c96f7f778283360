"""Running one Python block in the scope of a machine instance (rules R2, R3, R10, E2, E5).

The block runs in a namespace (`namespaces.py`) holding builtins and host bindings (with
`lrp`); names of declared variables resolve, innermost first, through the instance's
lexical chain of machine variables, then the globals, read and assigned where they are
declared at the moment of use. Every other assignment stays local to that execution.
`Helper` is the `lrp` object blocks see.
"""

from __future__ import annotations

import builtins
import math
import numbers
from collections.abc import Callable, Mapping
from threading import get_ident
from types import TracebackType
from typing import Any

from ..language.syntax import Block, Code
from .clock import Clock
from .instances import Instance
from .interrupts import BlockGuard, BlockInterrupted, Run, RunningBlock
from .namespaces import InstanceNamespace, LiveNamespace, Scope, initial_names, read_names
from .values import short_repr, timeout_ms

_MISSING = object()
#: What to make of a run that failed or overran the budget: (block, instance path, where,
#: value, failure or None, ms spent) -> (ok, value), reporting it.
Report = Callable[[Block, str, str, Any, "BaseException | None", float], tuple[bool, Any]]


def _unreported(block: Block, path: str, where: str, value: Any,
                failure: BaseException | None, spent: float) -> tuple[bool, Any]:
    return failure is None, None if failure is not None else value


def locate(error: BaseException, block: Block, filename: str) -> tuple[int, int]:
    """The `.lrp` line and column of the innermost point of `block` where `error` arose.

    Frames of other blocks (a lambda stored by another block, say) are passed over: their
    columns would be measured against the wrong block. Without a frame inside `block`, the
    block's own position is used.
    """
    traceback: TracebackType | None = error.__traceback__
    innermost: TracebackType | None = None
    first, last = block.span.line, block.span.end_line
    while traceback is not None:
        code = traceback.tb_frame.f_code
        lineno = traceback.tb_lineno  # None in a compiled step's own code (compiled.py)
        if code.co_filename == filename and lineno is not None and first <= lineno <= last:
            innermost = traceback
        traceback = traceback.tb_next
    if innermost is None:
        return block.span.line, block.span.column
    line = innermost.tb_lineno
    column = 0
    if innermost.tb_lasti >= 0:
        positions = list(innermost.tb_frame.f_code.co_positions())
        index = innermost.tb_lasti // 2
        if index < len(positions):
            start_line, _, start_column, _ = positions[index]
            line = start_line or line
            column = start_column or 0
    return line, column + block.code.column_offset + 1


class Evaluator:
    """Executes blocks for one interpreter, measuring their time with `timer` (seconds)."""

    def __init__(
        self,
        bindings: Mapping[str, Any],
        timer: Callable[[], float],
        slow_block_ms: float,
        filename: str,
    ) -> None:
        self.base: dict[str, Any] = {"__builtins__": builtins, **bindings}
        self.globals: Scope = {}
        self.timer = timer
        self.slow_block_ms = slow_block_ms
        self.filename = filename
        self.slept_ms = 0.0  # real time spent in lrp.sleep, excluded from the slow-block budget
        self.guard = BlockGuard()  # the window in which Interpreter.interrupt() can strike
        self.guard.slept_before = self.slept_before
        #: The run (the guard's window) the last lrp.sleep was in, and the ms slept in it.
        self.slept_run: Run | None = None
        self.slept_in_run = 0.0
        self.sleeping_since: float | None = None  # on the timer, while in lrp.sleep
        self.report: Report = _unreported  # see `run_kept`
        self._initial = initial_names(self.base)
        self._epoch = 0
        self._readers: dict[str, dict[str, Any]] = {}  # by machine path (`reader_namespace`)
        self._readers_epoch = 0

    def new_epoch(self) -> None:
        """Variables may have been added or removed (an update, a restart), or the host
        bindings changed: instances' kept namespaces are rebuilt when next used."""
        self._epoch += 1
        self._initial = initial_names(self.base)

    @property
    def initial(self) -> Scope:
        """The builtins, then the host bindings (with ``lrp``), in this epoch: what a
        block's name that is no variable is looked up in (not to be changed)."""
        return self._initial

    def slept_in(self, run: Run) -> float:
        """The ms spent in lrp.sleep so far during `run` (a window of the guard)."""
        return self.slept_in_run if self.slept_run is run else 0.0

    def slept_before(self, run: Run) -> float:
        """`slept_ms` when `run` (open now) started: every sleep since was in it (blocks
        run inside it share its window)."""
        return self.slept_ms - self.slept_in(run)

    def busy_ms(self, block: RunningBlock) -> float:
        """How long `block` (running now) has been busy, in ms, not counting lrp.sleep;
        for the watchdog's thread (a racing sleep only makes it read low)."""
        now = self.timer()
        slept = self.slept_ms - block.slept_ms
        sleeping = self.sleeping_since
        if sleeping is not None:
            slept += (now - sleeping) * 1000.0
        return (now - block.started) * 1000.0 - slept

    def namespace(self, scopes: list[Scope], globals_: Scope | None = None) -> LiveNamespace:
        """The globals of one execution: the bindings, with the variables seen live."""
        return LiveNamespace(self.base, (*scopes, self.globals if globals_ is None else globals_))

    def run(
        self, block: Block, scopes: list[Scope], where: str = "", path: str = "",
        globals_: Scope | None = None,
    ) -> tuple[Any, BaseException | None, float]:
        """Run `block` in a fresh namespace; returns (value, exception or None, real ms
        spent outside lrp.sleep).

        `scopes` holds the variable dicts of the instance and its lexical chain, innermost
        first; `globals_` replaces the globals (an update re-initialising one sees fewer);
        `where` and `path` name the block for `Interpreter.interrupt()`. A block that
        is interrupted fails with `BlockInterrupted`. Exceptions other than `Exception`
        (KeyboardInterrupt, SystemExit) propagate.
        """
        code = block.code
        namespace = self.namespace(scopes, globals_)
        try:
            return self.run_in(block, namespace, where, path)
        finally:
            globals_ = self.globals if globals_ is None else globals_
            if code.assigns is None:
                self._write_back(namespace, scopes, globals_)
            elif code.assigns:
                self._write_back_names(namespace, scopes, code.assigns, globals_)

    def run_kept(self, block: Block, instance: Instance, where: str) -> tuple[bool, Any]:
        """Run a simple block (`namespaces.is_simple`) in `instance`'s kept namespace:
        (True, its value), or what `report` makes of a failure or an overrun.

        On the path of most blocks that are not reading blocks (those run in compiled
        steps, compiled.py): the window is opened and closed here without calls (the
        protocol of `BlockGuard`)."""
        namespace = instance.namespace
        if namespace is None or namespace.epoch != self._epoch:
            namespace = instance.namespace = InstanceNamespace(
                self._initial, (*instance.scopes, self.globals), self._epoch)
        guard = self.guard
        if guard.window is not None:  # run from inside another block: share its window
            value, failure, spent = self.run_in(block, namespace, where, instance.path)
        else:
            code = block.code
            span = block.span
            timer = self.timer
            slept_before = self.slept_ms
            started = timer()
            value = None
            failure = None
            try:
                try:
                    guard.thread = get_ident()
                    guard.window = ((where, span.line, span.column), instance.path, started)
                    if code.body is not None:
                        exec(code.body, namespace)
                    if code.tail is not None:
                        value = eval(code.tail, namespace)
                finally:
                    guard.window = None
                    if guard.pending and guard.settle():
                        failure = BlockInterrupted()
            except BlockInterrupted as error:
                guard.close()  # it may have struck before the window was closed
                failure = error
            except Exception as error:
                failure = error
            finally:
                if code.assigns:
                    namespace.forget(code.assigns)
            spent = (timer() - started) * 1000.0 - (self.slept_ms - slept_before)
        if failure is None and spent <= self.slow_block_ms:
            return True, value
        return self.report(block, instance.path, where, value, failure, spent)

    def reader_namespace(self, machine_path: str) -> dict[str, Any]:
        """The exact-dict namespace the reading blocks (`namespaces.is_reader`) of the
        machine's instances run in, in this epoch: the builtins and host bindings, where
        the compiled step (compiled.py) puts each variable a block reads just before it
        runs. Python finds every name in it without a call. One per machine is enough: the
        instances of a machine are laid out alike, readers bind no name, and a reader runs
        only when no other block does."""
        if self._readers_epoch != self._epoch:
            self._readers = {}
            self._readers_epoch = self._epoch
        namespace = self._readers.get(machine_path)
        if namespace is None:
            namespace = self._readers[machine_path] = dict(self._initial)
        return namespace

    def reads_of(self, code: Code, instance: Instance) -> tuple[tuple[str, int], ...]:
        """What is put into the reader namespace before `code` runs in an instance laid
        out as `instance` (the same for every instance of its machine in an epoch): each
        variable it may read, with the index of the scope that holds it (the instance's
        scopes, innermost first, then the globals)."""
        chain = (*instance.scopes, self.globals)
        reads = []
        for name in sorted(read_names(code)):
            for depth, scope in enumerate(chain):
                if name in scope:
                    reads.append((name, depth))
                    break
        return tuple(reads)

    def refresh(self, instance: Instance, name: str) -> None:
        """A variable was set from outside a block (a host callback calling `set_variable`)
        while a block of `instance` runs: if that is a reading block, it sees the new value
        at once too."""
        namespace = self._readers.get(instance.machine.path)
        if namespace is not None and name in namespace:
            for scope in (*instance.scopes, self.globals):
                if name in scope:
                    namespace[name] = scope[name]
                    return

    def run_in(self, block: Block, namespace: LiveNamespace | InstanceNamespace,
               where: str = "", path: str = "") -> tuple[Any, BaseException | None, float]:
        """Run `block` in `namespace`, as `run` does (a kept namespace forgets what the
        block bound for itself)."""
        code = block.code
        span = block.span
        timer = self.timer
        guard = self.guard
        slept_before = self.slept_ms
        started = timer()
        value: Any = None
        failure: BaseException | None = None
        try:
            try:
                if guard.window is None:
                    guard.thread = get_ident()
                guard.open(((where, span.line, span.column), path, started))
                if code.body is not None:
                    exec(code.body, namespace)
                if code.tail is not None:
                    value = eval(code.tail, namespace)
            finally:
                if guard.close():
                    failure = BlockInterrupted()
        except BlockInterrupted as error:
            guard.close()  # it may have struck before the window was closed
            failure = error
        except Exception as error:
            failure = error
        finally:
            if code.assigns:
                namespace.forget(code.assigns)
        spent = (timer() - started) * 1000.0 - (self.slept_ms - slept_before)
        return (None if failure is not None else value), failure, spent

    def _write_back_names(
        self, namespace: dict[str, Any], scopes: list[Scope], names: frozenset[str],
        globals_: Scope,
    ) -> None:
        """Write back the names the block may have bound, each to its innermost scope."""
        for name in names:
            for scope in (*scopes, globals_):
                if name in scope:
                    new = namespace.get(name, _MISSING)
                    if new is not _MISSING and new is not scope[name]:
                        scope[name] = new
                    break

    def _write_back(self, namespace: dict[str, Any], scopes: list[Scope], globals_: Scope
                    ) -> None:
        seen: set[str] = set()
        for scope in (*scopes, globals_):
            updates = []
            for name, old in scope.items():
                if name in seen:
                    continue
                seen.add(name)
                new = namespace.get(name, _MISSING)
                if new is not old and new is not _MISSING:
                    updates.append((name, new))
            scope.update(updates)


#: The longest `lrp.sleep`, s, whatever the clock: longer ones are refused, since a real
#: clock cannot sleep for 1e300 s and a manual one would jump to 300-digit timestamps.
MAX_SLEEP_S = 86_400.0


class Helper:
    """The `lrp` object every block sees: `lrp.sleep(seconds)` and `lrp.now()` (ms)."""

    def __init__(self, evaluator: Evaluator, clock: Clock, now: Callable[[], float]) -> None:
        self._evaluator = evaluator
        self._clock = clock
        self._now = now

    def sleep(self, seconds: float) -> None:
        """Block the interpreter for `seconds` of interpreter time (the paper's delaySec:).

        The interpreter's clock sleeps (a ManualClock just advances); the real time this
        takes does not count towards the slow-block budget.
        """
        number = timeout_ms(seconds)  # a float, or None for a non-number, NaN or < 0
        if (number is None and isinstance(seconds, numbers.Integral)
                and not isinstance(seconds, bool) and seconds > 0):
            number = MAX_SLEEP_S * 2  # an int too large for a float: too long as well
        if number is not None and MAX_SLEEP_S < number < math.inf:
            raise ValueError(f"lrp.sleep() sleeps at most {MAX_SLEEP_S:g} seconds (a day), "
                             f"got {short_repr(seconds)}")
        if number is None or not math.isfinite(number):
            raise ValueError("lrp.sleep() needs a finite non-negative number of seconds, "
                             f"got {short_repr(seconds)}")
        evaluator = self._evaluator
        run = evaluator.guard.window  # the block's run (or that of the one it runs in)
        started = evaluator.timer()
        evaluator.sleeping_since = started
        try:
            self._clock.sleep(number * 1000.0)
        finally:
            slept = (evaluator.timer() - started) * 1000.0
            # the run's share first: a reader in between counts low, not high
            if evaluator.slept_run is run:
                evaluator.slept_in_run += slept
            else:
                evaluator.slept_in_run = slept
                evaluator.slept_run = run
            evaluator.slept_ms += slept
            evaluator.sleeping_since = None  # after the sum: a reader may count low, not high

    def now(self) -> float:
        """Interpreter time in milliseconds."""
        return self._now()

    def __repr__(self) -> str:
        return "<lrp helper: sleep(seconds), now()>"
