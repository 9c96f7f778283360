"""The always-on interpreter: one program value, one run, stepped between live edits.

The semantics of a step, stated once (see docs/semantics.md): the root instances are
processed in spawn order. Processing an instance inspects, in lexical order, the transitions
of its machine whose source is the active state together with its wildcard transitions; the
first whose trigger holds fires (exit the active state, children first, deepest first, then
its onexit; record the transition; enter the target: timer, then onentry items in order),
and nothing more of that instance happens in this step. When none fires, the active state's
running block runs, then its child instances are processed in spawn order. Program errors
never stop a step: they become notifications.

Processing an instance runs its active state's compiled step (compiled.py): the work above
written out as Python once per state and program version. Instances come and go, enter and
leave states in `Lifecycle` (lifecycle.py).
"""

from __future__ import annotations

import math
import threading
import time as _time
from collections.abc import Callable, Iterable, Mapping, Sized
from threading import get_ident
from typing import Any

from ..language.blocks import program_blocks
from ..language.modules import link
from ..language.parser import parse
from ..language.syntax import Program
from .breakpoints import Breakpoints
from .clock import Clock, MonotonicClock
from .compiled import StepCompiler
from .debugging import Debugging
from .evaluator import Evaluator, Helper
from .execution import BlockRunner
from .holdings import Holdings
from .index import ProgramIndex
from .inspection import Inspection
from .instances import Instance
from .lifecycle import Lifecycle
from .live import LiveUpdates
from .notices import Notices, Observer
from .planner import POLICIES
from .records import Notification, Record, StepRecord, UpdateResult
from .steplock import StepLock
from .time_control import TimeControl, milliseconds
from .triggers import Triggers
from .values import expected_program
from .version import ProgramVersion
from .view import RunView, build_view

#: After a step the view is rebuilt only when the last one is this old (s): at 1 kHz,
#: 200 views a second, not 1000; `view()` between steps is always exact.
VIEW_EVERY_S = 0.005
#: The loop of ticks (`tick_until`) reads the wall clock not after every step but every so
#: many steps: as many as took about VIEW_EVERY_S / LOOK_PARTS the last time (`_look`), and
#: never more than `LOOK_EVERY_MAX` steps apart.
LOOK_PARTS = 4
LOOK_EVERY_MAX = 512


class Interpreter(Lifecycle, Inspection, LiveUpdates, Debugging):
    """Runs an LRP program; constructing one starts it (initialises globals, runs spawns).

    `subscribers` are subscribed before the start, so they receive its records as well;
    `breakpoints` (texts, see `it.breakpoints`) are set before it, so a start can pause.
    `update_policy` says what a live update that leaves a live instance undefined does:
    ``"local"`` (the default) keeps renamed elements running and restarts only the state or
    instance concerned; ``"paper"`` restarts the whole program, as the paper does (see
    docs/live-updates.md).
    `block_timeout_ms` (off when None) has the watchdog interrupt any block busy for longer.

    Public methods are safe to call from any thread. Changes (`step`, `update`, `restart`,
    `set_variable`) are applied between steps, so from another thread they wait for the
    step that is running. Queries never wait: from another thread while a step runs, they
    answer from the view published after the last step (`view()`). From inside a step (a
    block or a subscriber), `step`, `update` and `restart` raise `RuntimeError`: they cannot
    be applied in the middle of a step.
    """

    def __init__(
        self,
        program: str | Program,
        bindings: Mapping[str, Any] | None = None,
        clock: Clock | None = None,
        *,
        filename: str = "<program>",
        slow_block_ms: float = 500.0,
        timer: Callable[[], float] = _time.perf_counter,
        subscribers: Iterable[Observer] = (),
        breakpoints: Iterable[str] = (),
        update_policy: str = "local",
        block_timeout_ms: float | None = None,
    ) -> None:
        if update_policy not in POLICIES:
            raise ValueError(f"update_policy must be one of {', '.join(map(repr, POLICIES))}, "
                             f"got {update_policy!r}")
        self.update_policy = update_policy
        if isinstance(program, str):
            program = link(parse(program, filename))  # its modules, if it imports any
        elif not isinstance(program, Program):
            raise TypeError(expected_program("Interpreter()", program))
        self.clock: Clock = clock if clock is not None else MonotonicClock()
        self._lock = StepLock()  # reentrant; a step takes it in two C calls (steplock.py)
        self._times = TimeControl(self.clock)
        self._notices = Notices(self.time)
        self._entering: list[tuple[str, str]] = []  # (machine path, state) whose onentry runs
        self._busy = False
        self._stopping = threading.Event()
        self._looping = False
        self.step_count = 0
        #: Set when the last `tick_until` ended in a step that raised (KeyboardInterrupt).
        self.cut_short = False
        self.program_version = 1  # grows with every update that changes the program
        self._evaluator = Evaluator({}, timer, slow_block_ms, program.filename)
        self._globals = self._evaluator.globals
        self.helper = Helper(self._evaluator, self.clock, self.time)
        self._evaluator.base.update({"lrp": self.helper, **(bindings or {})})
        self._blocks = BlockRunner(self._evaluator, self._notices, lambda: self.program)
        self._version = ProgramVersion.of(program)  # program, index, elements: swapped whole
        self._triggers = Triggers(lambda: self._version.index, self._blocks, self._notices,
                                  self._times.now, self._evaluator.globals)
        self._steps = StepCompiler(self._evaluator, self._blocks, self._triggers,
                                   self._notices, self._times, self._fire, self._transit,
                                   self._process)
        self.roots: list[Instance] = []
        self._holdings = Holdings()
        # What `tick_until` looks at only now and then, not after every step: at the end of
        # step `_attend_at` (`_attend`). Anything that needs a look sooner lowers it (to 0:
        # after the step that runs), having first changed what the look will find.
        self._attend_at = 0
        self._breaking = False  # breakpoints are set: their hits are looked at every step
        self._wall = _time.perf_counter  # the clock of the views' cadence
        self._look_at = 0  # the step after which `tick_until` next reads the clock
        self._look_every = 1  # how many steps apart it reads it (`_look`)
        self._looked = (0, -math.inf)  # the step count and the clock at the last read
        self.breakpoints = Breakpoints(lambda: self.program)
        # what `step()` does, `tick()` itself (an attribute: no method call on the way), and
        # the runner's loop of ticks (`tick_until`)
        self._take_step, self.tick, self.tick_until = (  # type: ignore[method-assign]
            self._stepper())  # type: ignore[assignment]
        self.breakpoints.attach(self._watch_breakpoints)  # heard while there are some
        for spec in breakpoints:  # before the start too: a start state can be hit
            self.breakpoints.add(spec)
        for subscriber in subscribers:  # before the start, so they see its records too
            self.subscribe(subscriber)
        self._view: RunView | None = None
        self._unwatch: Callable[[], None] | None = None
        self._block_timeout_ms: float | None = None
        self.block_timeout_ms = block_timeout_ms
        self._changes = self._view_changes = 0  # changes but steps (`step_count` counts those)
        self._built_at = self._view_due = -math.inf
        self._start()
        self._report_python_warnings(program_blocks(program))
        if self.breakpoints.hits:
            self._break()
        self._publish()

    # -- program and time ----------------------------------------------------------------

    @property
    def program(self) -> Program:
        return self._version.program

    @property
    def _index(self) -> ProgramIndex:
        return self._version.index

    def _swap(self, version: ProgramVersion, *, changed: bool = True) -> None:
        """Run `version` from now on; a `changed` one (a non-empty diff) lets every problem
        be reported again (E4)."""
        self._version = version
        self._evaluator.filename = version.program.filename
        self._new_epoch()
        if changed:
            self.program_version += 1
            self._notices.forget()

    def time(self) -> float:
        """Interpreter time in ms: the clock, less the time spent paused."""
        return self._times.now()

    @property
    def paused(self) -> bool:
        return self._times.paused

    @property
    def delay_ms(self) -> float:
        """The delay between steps of `run()`; may be changed while running."""
        return self._times.delay_ms

    @delay_ms.setter
    def delay_ms(self, value: float) -> None:
        self._times.delay_ms = milliseconds("delay_ms", value)

    @property
    def paused_step_ms(self) -> float | None:
        """The interpreter time one `step()` lets pass while paused; None (the default)
        means the run delay, or 10 ms when that is 0."""
        return self._times.paused_step_ms

    @paused_step_ms.setter
    def paused_step_ms(self, value: float | None) -> None:
        self._times.paused_step_ms = None if value is None else milliseconds(
            "paused_step_ms", value
        )

    # -- observers and notifications -----------------------------------------------------

    @property
    def notifications(self) -> list[Notification]:
        """The notifications so far (at most the last 1000), newest last."""
        return self._notices.notifications

    def subscribe(self, callback: Observer) -> Callable[[], None]:
        """Call `callback` with every Record, Notification and UpdateResult as it happens.

        Callbacks run on the interpreter's thread between or inside steps: keep them cheap
        (hand the record to a queue). Returns a function that unsubscribes.
        """
        return self._notices.subscribe(callback)

    def on_release(self, types: tuple[type, ...], listener: Callable[[Any], None],
                   opaque: tuple[type, ...] = ()) -> Callable[[], None]:
        """Call `listener(value)` on the interpreter's thread, after a step, update or
        restart, for each value of `types` that no variable holds any more, directly or
        inside containers and objects (a publisher dropped by an edit is a handle to close;
        `lrp.runtime.holdings` says how deep it looks, not into `opaque` types). Returns a
        function that stops it."""
        with self._lock:
            stop = self._holdings.listen(types, listener, self._scopes(), opaque)
            self._attend_at = 0  # `tick_until` looks at the holdings after every step now
            return stop

    def _watch_breakpoints(self, observe: Observer) -> Callable[[], None]:
        """`Breakpoints.attach`'s subscribe (called, from any thread, while breakpoints are
        set): subscribe `observe`, and have `tick_until` look for hits after every step."""
        unsubscribe = self._notices.subscribe(observe)
        self._breaking = True
        self._attend_at = 0  # after `_breaking`: a look that reads it first looks again

        def stop() -> None:
            unsubscribe()
            self._breaking = False

        return stop

    def _scopes(self) -> list[dict[str, Any]]:
        return [self._globals, *(i.variables for i in self.instances())]

    def _released(self) -> None:
        if self._holdings.active:
            self._holdings.check(self._scopes())

    def _emit(self, record: Record | Notification | UpdateResult) -> None:
        self._notices.emit(record)

    def _notify(
        self, kind: str, message: str, path: str, site: object,
        line: int | None = None, column: int | None = None, severity: str = "error",
        file: str | None = None,
    ) -> None:
        self._notices.notify(kind, message, path, site, line, column, severity, file=file)

    def _claim(self, what: str) -> None:
        """Mark a step, update or restart as running (the lock held); refuse one nested
        inside another. The caller resets `_busy` when done."""
        if self._busy:
            raise RuntimeError(
                f"{what} cannot be called from inside a step or an update (from a block "
                "or a subscriber); call it between steps"
            )
        self._busy = True

    # -- running blocks ------------------------------------------------------------------

    def _new_epoch(self) -> None:
        """Variables may have been added or removed (an update, a restart): kept
        namespaces are rebuilt and states planned afresh when next used."""
        self._blocks.new_epoch()
        self._triggers.new_version()

    # -- one step ------------------------------------------------------------------------

    def step(self) -> StepRecord:
        """One interpretation step (R8), and what it did. While paused, it counts as one
        step period."""
        records: list[Record | Notification] = []
        return self._take_step(records)  # type: ignore[return-value]  # given a list

    def tick(self) -> None:
        """One step, as `step()` takes it, without making its `StepRecord` (a loop that
        does not read it, as `lrp run`'s, saves that; subscribers hear every record as
        ever). Each interpreter replaces this method by its own `_stepper` closure."""
        self._take_step(None)

    def tick_until(self, commands: Sized, after_step: Callable[[float], object],
                   step_ms: float) -> None:
        """`tick()` then `after_step(step_ms)`, over and over until `commands` (a queue)
        is not empty, which is looked at before each step: the loop of a run that nothing
        paces (`Runner`, ``lrp run --speed max``). A step that raises ends it with
        `cut_short` set (`step_count` counts that step, the loop did not complete it). Each
        interpreter replaces this method by its own `_stepper` closure, `tick()` written
        out in the loop."""
        self.cut_short = False
        while not commands:
            try:
                self.tick()
            except BaseException:
                self.cut_short = True
                raise
            after_step(step_ms)

    def _stepper(self) -> tuple[
            Callable[[list[Record | Notification] | None], StepRecord | None],
            Callable[[], None], Callable[[Sized, Callable[[float], object], float], None]]:
        """`_take_step(records)`: `step()`, collecting the step's records into `records` (a
        StepRecord of them is returned), or none of that when it is None; `tick()`, that
        step for None; and `tick_until`, ticks in a loop, the step written out in it. Closures over
        the parts of the run that never change, made once: a step reads each of them
        without an attribute lookup."""
        lock, notices, triggers = self._lock, self._notices, self._triggers
        guard, times, prepare = self._evaluator.guard, self._times, self._steps.prepare
        holdings, breakpoints, wall = self._holdings, self.breakpoints, _time.perf_counter
        # The lock's token (`StepLock`): taking it is one pop, giving it back one append; a
        # step inside a step (a block calling `step()`) or another thread holding it finds
        # none and goes the long way (`acquire_as`), and `_busy` refuses the former.
        free = lock.free

        def take_step(records: list[Record | Notification] | None) -> StepRecord | None:
            me = get_ident()  # the lock's holder, and the blocks' thread (for an interrupt)
            try:
                free.pop()
            except IndexError:  # (only a wait in it can raise, KeyboardInterrupt)
                lock.acquire_as(me)
            except BaseException:  # a signal struck just after the pop: not taken
                lock.give_back()
                raise
            else:
                lock.owner = me
            try:
                if self._busy:
                    self._claim("tick()" if records is None else "step()")  # raises
                self._busy = True
                notices.step_records = records
                if triggers.cache:
                    triggers.new_step()
                guard.thread = me
                try:
                    if times.frozen_at is None:
                        generation = triggers.generation
                        # `_process`, written out; only an update or a restart, never a
                        # step, changes the roots (and a step cannot run inside either)
                        for root in self.roots:
                            plan = root.plan
                            if plan is None or plan.generation != generation:
                                plan = prepare(root)
                            run = plan.step  # (a slot: read, then called; see `_process`)
                            run(root)  # type: ignore[misc]  # prepared
                    else:  # paused: one step period passes
                        with times.stepping():
                            for root in tuple(self.roots):
                                self._process(root)
                finally:
                    self.step_count += 1
                    if breakpoints.hits:
                        self._break()
                    notices.step_records = None
                    self._busy = False
                    # `_publish(every_s=VIEW_EVERY_S)`, written out (a step is a change)
                    now = wall()
                    if now >= self._view_due:
                        self._build_view(now)
                if holdings.active:
                    self._released()
                if records is None:
                    return None
                frozen = times.frozen_at  # `times.now()`, written out
                return StepRecord(self.step_count, (times.clock.now() if frozen is None else
                                                    frozen) - times.offset, tuple(records))
            finally:
                if lock.depth:  # `lock.release()`, written out
                    lock.depth -= 1
                else:
                    lock.owner = 0
                    free.append(True)
                    if lock.waiting:
                        lock.hand_over()

        def tick() -> None:
            """`take_step(None)`: the step of a paced loop (`lrp run`'s runner, `run()`),
            which waits between steps; the free loop's is written out in `tick_until`."""
            take_step(None)

        def tick_until(commands: Sized, after_step: Callable[[float], object],
                       step_ms: float) -> None:
            """`tick()` then `after_step(step_ms)`, over and over until `commands` is not
            empty (checked before each step): `tick()` written out in a loop, the thread
            read once (the runner's free loop, ``lrp run --speed max``, so each line
            counts). A `while True` with a test inside: CPython 3.11 specialises a
            function entered once only through its unconditional backward jump. A step
            that raises ends the loop, `cut_short` set (the loop took one step less).

            What `tick()` looks at after every step (breakpoint hits, the holdings, the
            wall clock of the views' cadence) is looked at here only at the end of step
            `_attend_at` (`_attend`): every step while breakpoints are set or the holdings
            watched, else every so many steps for the clock (`_look`). The lock is taken
            once and kept from step to step, `after_step` included, while no other thread
            waits for it (`lock.waiting`): so `after_step` must not wait for another thread
            that calls the interpreter (as a subscriber must not)."""
            me = get_ident()
            self.cut_short = False
            self._attend_at = 0  # a look after the first step (a loop cut short left any)
            while True:
                if commands:
                    return
                try:
                    free.pop()
                except IndexError:  # held: by another thread, or by this one: `tick()`, below
                    pass
                except BaseException:  # a signal struck just after the pop: not taken
                    lock.give_back()
                    raise
                else:
                    # `tick()` with the token in hand, written out, again and again: the
                    # lock was free, so no step, update or restart runs (each holds it while
                    # `_busy`), and none can begin while the loop keeps it, from one step to
                    # the next (`after_step` included), until a command comes or another
                    # thread waits for it (it gets the lock then, as at the end of a step)
                    try:
                        lock.owner = me
                        guard.thread = me  # (a step of another thread's may have changed it)
                        while True:
                            released = False
                            try:
                                self._busy = True
                                if triggers.cache:
                                    triggers.new_step()
                                try:
                                    if times.frozen_at is None:
                                        generation = triggers.generation
                                        for root in self.roots:
                                            plan = root.plan
                                            if plan is None or plan.generation != generation:
                                                plan = prepare(root)
                                            run = plan.step  # (see `_process`)
                                            run(root)  # type: ignore[misc]  # prepared
                                    else:  # paused: one step period passes
                                        with times.stepping():
                                            for root in tuple(self.roots):
                                                self._process(root)
                                finally:
                                    count = self.step_count + 1
                                    self.step_count = count
                                    if count >= self._attend_at:
                                        released = self._attend(count)  # hits, the view
                                    self._busy = False
                                if released:  # the holdings are watched
                                    self._released()
                            except BaseException:  # the step did not complete: not one taken
                                self.cut_short = True
                                raise
                            after_step(step_ms)
                            if commands:
                                break
                            if lock.waiting:
                                break
                    finally:  # no `depth` to look at: the token was popped
                        lock.owner = 0
                        free.append(True)
                        if lock.waiting:
                            lock.hand_over()
                    continue
                try:  # the long way: wait for the lock, or refuse a step inside a step
                    tick()
                except BaseException:
                    self.cut_short = True
                    raise
                after_step(step_ms)

        return take_step, tick, tick_until

    def _attend(self, count: int) -> bool:
        """`tick_until`'s look, at the end of step `count` (the lock held, `_busy`, which it
        ends): pause on breakpoint hits, read the clock when due (`_look`), say when to look next:
        after the next step while breakpoints are set or the holdings watched (then True:
        look at them once the step has completed). The next look is written before what
        brings it nearer is read: a change on another thread (`_watch_breakpoints`) writes
        in the other order, so neither misses the other."""
        try:
            if self.breakpoints.hits:
                self._break()
        finally:
            self._busy = False  # (the view, below, may take a while: a signal in it too)
        if count >= self._look_at:
            self._look(count)
        self._attend_at = self._look_at
        watched = self._holdings.active
        if watched or self._breaking:
            self._attend_at = count + 1
        return watched

    def _look(self, count: int) -> None:
        """Read the wall clock after step `count`: build the view when it is due (every
        `VIEW_EVERY_S`), and read the clock again after as many steps as took about a
        `LOOK_PARTS`th of that since the last read (at most twice as many as this time,
        and no more than it takes to the view's next due time; a step slower than that:
        after the next one). A reader that finds the view older than
        `VIEW_EVERY_S` while steps run (`_stale`) has the next step's end read it."""
        now = self._wall()
        if now >= self._view_due:
            self._build_view(now)
        looked_step, looked_at = self._looked
        every = self._look_every
        took = now - looked_at
        if took > 0.0:
            step_s = took / (count - looked_step)
            every = min(int(VIEW_EVERY_S / (LOOK_PARTS * step_s)), 2 * every,
                        int((self._view_due - now) / step_s) + 1)  # none long past due
        else:  # the same reading (a coarse clock), or the first
            every *= 2
        every = self._look_every = max(1, min(every, LOOK_EVERY_MAX))
        self._looked = (count, now)
        self._look_at = count + every

    def _stale(self) -> None:
        """A reader on another thread got the published view, not one made for it: if that
        is older than `VIEW_EVERY_S` (the steps got slower since `tick_until` last read the
        clock), the end of the step that runs reads the clock and publishes a new one."""
        if self._wall() - self._built_at >= VIEW_EVERY_S:
            self._look_at = 0
            self._attend_at = 0

    def _process(self, instance: Instance) -> None:
        plan = instance.plan  # its state's, with its compiled step (compiled.py), if valid
        if plan is None or plan.generation != self._triggers.generation:
            plan = self._steps.prepare(instance)
        # `step` is a slot holding a function, not a method: `plan.step(...)` would be a
        # method load, which CPython 3.11 cannot specialise for a slot (its generic path,
        # a type lookup and the slot's descriptor, each time); an attribute read can be
        run = plan.step
        run(instance)  # type: ignore[misc]  # prepared

    # -- running continuously ------------------------------------------------------------

    def run(self, delay_ms: float | None = None, *, steps: int | None = None) -> None:
        """Step until `stop()` (or `steps` steps), waiting `delay_ms` between steps.

        The delay is spent on the interpreter's clock, so a ManualClock just advances. While
        paused, no steps are taken and the loop waits. A `stop()` that comes before the loop
        starts (a thread not yet scheduled) still ends it: the stop request is consumed when
        `run()` returns. One loop at a time: a second concurrent `run()` raises RuntimeError.
        """
        if delay_ms is not None:
            self.delay_ms = delay_ms
        with self._lock:
            if self._looping:
                raise RuntimeError("run() is already looping; stop() it first")
            self._looping = True
        taken = 0
        try:
            times = self._times
            while not self._stopping.is_set() and (steps is None or taken < steps):
                if times.frozen_at is not None:  # `paused`, between steps
                    self._stopping.wait(0.02)
                    continue
                self.tick()
                taken += 1
                self._times.wait_delay(self._stopping)
        finally:
            self._looping = False
            self._stopping.clear()

    def stop(self) -> None:
        """Make a `run()` loop return after its current step."""
        self._stopping.set()

    def pause(self) -> None:
        """Stop stepping in `run()`; interpreter time stands still while paused."""
        with self._lock:
            self._times.pause()
            self._publish()

    def resume(self) -> None:
        with self._lock:
            self._times.resume()
            self._publish()

    def restart(self) -> None:
        """Start the program from scratch: instances discarded without exit actions."""
        with self._lock:
            self._claim("restart()")
            try:
                self._notices.forget()
                self._restart("restart requested")
                if self.breakpoints.hits:
                    self._break()
            finally:
                self._busy = False
                self._publish()
            self._released()


    # -- inspection (the queries are in `Inspection`) -------------------------------------

    def _publish(self, every_s: float = 0.0) -> None:
        """The run changed: build the view readers get (after a step, only when the last
        one is `every_s` old; `view()` builds a newer one between steps on demand)."""
        self._changes += 1
        now = _time.perf_counter()
        if now - self._built_at >= every_s:
            self._build_view(now)

    def _build_view(self, now: float) -> None:
        self._view_changes = self._changes + self.step_count
        self._built_at = now
        self._view_due = now + VIEW_EVERY_S
        self._view = build_view(self.step_count, self.time(), self.paused, self.program,
                                self.program_version, self.roots, self._globals, self._index)

    def view(self) -> RunView:
        """The run as of the end of the last step (or update, restart, variable change):
        an immutable value, returned at once from any thread. While a step runs on another
        thread it is the view published before it (at most a few ms older than the last
        step's end); between steps it is exact."""
        if self._view_changes != self._changes + self.step_count:
            if self._lock.acquire(blocking=False):
                try:
                    self._build_view(_time.perf_counter())
                finally:
                    self._lock.release()
            else:
                self._stale()
        view = self._view
        assert view is not None
        return view

    def last_view(self) -> RunView:
        """The view last published, without building a newer one (for a loop that reads
        it after every step); one older than `VIEW_EVERY_S` while steps run has the end of
        the step that runs publish a new one."""
        self._stale()
        view = self._view
        assert view is not None
        return view

    def snapshot(self, *, structure: bool = True) -> dict[str, Any]:
        """The runtime state as JSON-ready data, for UIs; without the program's `machines`
        when `structure` is false (compare `program_version` to know when it changed).
        Never waits for a step: during one, it shows the run as of the last step's end."""
        from .snapshot import take_snapshot

        return take_snapshot(self, self._current_view(), structure)

