"""The owner of a run: one loop that steps the interpreter, applies commands between steps,
moves the robot backend on, paces wall time, and publishes an immutable view.

Every way of running a program uses this loop (`lrp run`, `--watch`, `lrp edit`'s server),
so there is one run loop. Only the runner's thread touches the interpreter and the backend;
other threads send commands (edit, pause, resume, step, restart, set a variable, delay,
speed) through a queue and get a `concurrent.futures.Future` for each, and read `view()`,
which never waits. Commands are applied in the order they were submitted, whichever threads
submitted them; each `update` is numbered in that order (`UpdateFuture.number`), and its
future gets that update's own result. `interrupt()` is the exception: it must reach a block
that does not return, so it goes straight to `Interpreter.interrupt()`. The shape follows Sismic's
`AsyncRunner`: an interpreter, a clock, a pacing policy and a thread of its own.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from contextlib import AbstractContextManager, nullcontext
from typing import Any, NamedTuple, TypeVar

from ..language import LRPSyntaxError, Program, parse
from ..language.modules import link
from .backend import RobotBackend, RunEvent
from .feed import Feed
from .interpreter import Interpreter
from .interrupts import RunningBlock
from .notices import Observer, wants
from .pacing import Pacer, Pacing
from .records import StepRecord, UpdateResult
from .view import RunView

T = TypeVar("T")

#: A queued command: applied with False, or, once the run has ended, with True (its future
#: fails); it returns whether it ends a wait between steps.
Command = Callable[[bool], bool]

#: How often (s) an idle loop (paused, or nothing runs yet) looks at its stop conditions.
IDLE_WAKE_S = 0.05
#: The window (s of wall time) over which steps per second are measured.
RATE_WINDOW_S = 1.0
#: While running, how often (s) the loop looks for a newer interpreter view to publish.
VIEW_LOOK_S = 0.001

RUNNING, PAUSED, STOPPED = "running", "paused", "stopped"


class RunnerView(NamedTuple):
    """The run as the runner last published it: `status` is ``running``, ``paused`` or
    ``stopped`` (no program started yet, or the loop has ended); `run` is the
    interpreter's view (None before a program started).

    A named tuple rather than a frozen dataclass because one is published after every step:
    it is just as immutable, and several times cheaper to make."""

    status: str
    run: RunView | None
    steps: int
    steps_per_s: float
    delay_ms: float
    speed: float
    stop_reason: str | None = None
    #: The number of the last update handled, applied or refused (`UpdateFuture.number`;
    #: 0 before any): this view shows the run after it.
    last_update_number: int = 0


class UpdateFuture(Future[UpdateResult]):
    """The result of one `Runner.update`. `number` is its place among the updates submitted
    to this runner (1, 2, ...): the runner applies them in that order."""

    def __init__(self, number: int) -> None:
        super().__init__()
        self.number = number


def _runner_view(fields: tuple[str, RunView | None, int, float, float, float, str | None, int],
                 ) -> RunnerView:
    """`RunnerView(*fields)` without the named tuple's Python-level constructor."""
    view: RunnerView = tuple.__new__(RunnerView, fields)
    return view


Make = Callable[[Program, Sequence[Observer]], Interpreter]


class Runner:
    """Runs `program` (or, when None, the first program an `update` gives) on `backend`.

    Each step is `step_ms` of backend time (`backend.after_step`). `pacing` decides the wall
    time between steps (its `free`, when it has one, is read again after every command, as
    `set_delay` and `set_speed` are); a backend with a `before_step()` hears of each step
    just before it.
    `should_stop` is asked before every step (a reason ends the loop);
    `between_steps` runs on the loop's thread between steps. Everything the interpreter
    tells its subscribers also goes to `observers` (each hears the kinds it wants, see
    `lrp.runtime.notices.wants`) and, unless `live_feed` is false, to `feed`, for readers
    on other threads (`lrp edit`'s page; `lrp run` has none, so it keeps no feed). Each live
    update of a running program is applied inside `around_update()` (`lrp run` holds its
    log's records there, so the update prints before the records it caused).
    """

    def __init__(
        self,
        backend: RobotBackend,
        program: Program | None = None,
        *,
        step_ms: float = 10.0,
        pacing: Pacer | None = None,
        observers: Sequence[Observer] = (),
        should_stop: Callable[[Runner], str | None] | None = None,
        between_steps: Callable[[Runner], None] | None = None,
        around_update: Callable[[], AbstractContextManager[None]] = nullcontext,
        make: Make | None = None,
        feed: Feed[RunEvent] | None = None,
        live_feed: bool = True,
        wall: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.backend = backend
        # optional: a backend that wants to know when a step begins (a recording's clock)
        self._before_step: Callable[[], None] | None = getattr(backend, "before_step", None)
        self.step_ms = step_ms
        self.pacing: Pacer = pacing if pacing is not None else Pacing()
        self.feed: Feed[RunEvent] = feed if feed is not None else Feed()
        #: The runner's own subscriber: everything to the feed, or only breakpoints.
        heard: Observer = self._heard if live_feed else self._heard_breakpoint
        self.observers: tuple[Observer, ...] = (heard, *observers)
        self.should_stop = should_stop
        self.between_steps = between_steps
        self._around_update = around_update
        self.interpreter: Interpreter | None = None
        # The steps taken (`steps`): those counted one by one, and, while `_run_free` runs,
        # the interpreter's step count when it began (-1 otherwise), so that its loop need
        # not count them too. One tuple, replaced whole: a reader on another thread never
        # sees half of a change.
        self._counted: tuple[int, int] = (0, -1)
        self._program = program
        self._make: Make = make if make is not None else self._default_make
        self._wall = wall
        # Commands in the order they came: a deque, so the free loop's look at it between
        # two steps is a length read at C level (no call, no lock); `_arrived` wakes a wait.
        self._commands: deque[Command] = deque()
        self._arrived = threading.Event()
        # Held while a command is numbered and queued, and while the run ends: so numbers
        # follow the queue's order, and no command is queued after the last is failed.
        self._submitting = threading.RLock()
        self._updates_submitted = 0
        self.last_update_number = 0
        self._paused = False
        self._stop_reason: str | None = None
        self._stopping = False
        self._ended = threading.Event()
        self._step_started: float | None = None  # a step of `_take_step`: when it began
        self._looked_at = -IDLE_WAKE_S  # when the interpreter's view was last looked at
        self._rates: deque[tuple[float, int]] = deque()
        self._rating = threading.Lock()  # `_rates` is read by readers of `view()` too
        # While `_run_free` runs: it neither publishes nor reads a clock per step; `view()`
        # and `busy_for_s()` find out on the reader's thread (`_read_view`, `_busy_seen`).
        self._running_free = False
        self._read_view: RunnerView | None = None
        self._busy_seen: tuple[int, float] | None = None
        self._thread: threading.Thread | None = None
        self._view = RunnerView(STOPPED, None, 0, 0.0, self._delay(), self._speed())

    # -- reading, from any thread ---------------------------------------------------------

    @property
    def steps(self) -> int:
        """The steps this runner has taken (while its free loop runs, the interpreter's
        count of them)."""
        steps, since = self._counted
        interpreter = self.interpreter
        if since < 0 or interpreter is None:
            return steps
        return steps + interpreter.step_count - since

    def view(self) -> RunnerView:
        """The last published view; never waits. While the loop runs it is at most a few ms
        old (steps included); paused, after a command, and once the loop ended, exact.

        While nothing paces the run (`_run_free`), the loop publishes nothing: the reader
        builds the view from the interpreter's last published one (itself at most a few ms
        old) when that is newer than the view it has."""
        view = self._view
        if not self._running_free:
            return view
        interpreter = self.interpreter
        if interpreter is None:
            return view
        run = interpreter.last_view()
        read = self._read_view
        if read is not None and read.run is run:
            return read
        if run is view.run:
            return view
        steps = self.steps
        if run.step > steps:  # its last step, not yet counted by the loop: count it
            steps = run.step
        read = _runner_view((RUNNING, run, steps, self._rate(), self._delay(), self._speed(),
                             self._stop_reason, self.last_update_number))
        self._read_view = read
        return read

    @property
    def has_program(self) -> bool:
        """True once the runner has a program to run (given, or from an update)."""
        return self._program is not None or self.interpreter is not None

    def busy_for_s(self) -> float | None:
        """How long the step running now has been running (wall s), or None between steps.

        While nothing paces the run (`_run_free`, which reads no clock per step, and is in
        a step all but microseconds of the time) it is measured from when a caller first saw
        the step running: short of the truth by at most the time between two calls."""
        started = self._step_started
        if started is not None:
            return self._wall() - started
        if not self._running_free:
            return None
        steps, now = self.steps, self._wall()  # `steps` grows after each step
        seen = self._busy_seen
        if seen is None or seen[0] != steps:
            self._busy_seen = (steps, now)
            return 0.0
        return now - seen[1]

    def running_block(self) -> RunningBlock | None:
        """The block running now (`Interpreter.running_block()`), or None."""
        interpreter = self.interpreter
        return None if interpreter is None else interpreter.running_block()

    # -- commands, from any thread --------------------------------------------------------

    def submit(self, action: Callable[[], T], *, wake: bool = False) -> Future[T]:
        """Run `action` on the loop's thread between steps; its result or exception goes
        to the returned future. `wake` ends a wait between steps early (new pacing).
        Actions run in the order they were submitted."""
        return self._enqueue(Future(), action, wake)

    def _enqueue(self, future: Future[T], action: Callable[[], T], wake: bool) -> Future[T]:
        def command(cancelled: bool) -> bool:
            if cancelled:
                future.set_exception(RuntimeError("the run has ended"))
            elif future.set_running_or_notify_cancel():
                try:
                    future.set_result(action())
                except Exception as error:  # reported to the caller, the run goes on
                    future.set_exception(error)
                self._publish()
            return wake

        with self._submitting:
            if self._ended.is_set():
                future.set_exception(RuntimeError("the run has ended"))
            else:
                self._put(command)
        return future

    def _put(self, command: Command) -> None:
        self._commands.append(command)
        self._arrived.set()

    def update(self, source: str | Program, filename: str = "<program>") -> UpdateFuture:
        """Apply a new version of the program (the first one starts it). Updates from any
        number of threads are applied one at a time in the order of their numbers."""
        with self._submitting:
            self._updates_submitted += 1
            future = UpdateFuture(self._updates_submitted)
            self._enqueue(future, lambda: self._update(source, filename, future.number), False)
        return future

    def pause(self) -> Future[None]:
        return self.submit(self._pause, wake=True)

    def resume(self) -> Future[None]:
        return self.submit(self._resume, wake=True)

    def step(self) -> Future[StepRecord]:
        """One step while paused (RuntimeError while running or before a program runs)."""
        return self.submit(self._step_paused)

    def restart(self) -> Future[None]:
        return self.submit(lambda: self._require().restart())

    def set_variable(self, name: str, value: Any, instance: str | None = None) -> Future[None]:
        """Set a global (`instance` None) or a machine instance's variable (KeyError if
        there is no such variable)."""
        return self.submit(lambda: self._require().set_variable(name, value, instance=instance))

    def set_delay(self, delay_ms: float) -> Future[None]:
        return self.submit(lambda: self._set_pacing("delay_ms", delay_ms), wake=True)

    def set_speed(self, speed: float) -> Future[None]:
        return self.submit(lambda: self._set_pacing("speed", speed), wake=True)

    def interrupt(self, reason: str = "interrupted from the page") -> RunningBlock | None:
        """Make the block running now fail with a notification, straight through
        `Interpreter.interrupt()` (not queued: it is meant for a block that does not
        return). Returns the block interrupted, or None when none was running."""
        interpreter = self.interpreter
        return None if interpreter is None else interpreter.interrupt(reason)

    def stop(self, reason: str = "stopped") -> None:
        """End the loop after the current step (from any thread)."""
        def command(cancelled: bool) -> bool:
            self._stopping = True
            if self._stop_reason is None:
                self._stop_reason = reason
            return True

        self._put(command)

    # -- the loop -------------------------------------------------------------------------

    def start(self, name: str = "lrp-run") -> threading.Thread:
        """Run the loop on a thread of its own (daemon); `join()` waits for it."""
        self._thread = threading.Thread(target=self._run_quietly, name=name, daemon=True)
        self._thread.start()
        return self._thread

    def join(self, timeout_s: float | None = None) -> bool:
        """Wait for the loop to end; True if it has."""
        return self._ended.wait(timeout_s)

    def _run_quietly(self) -> None:
        try:
            self.run()
        except Exception as error:  # a bug: end the run, say so in the view
            self._stop_reason = f"the run stopped on an internal error: {error!r}"
            self._publish()

    def run(self) -> str:
        """Step until a stop condition or `stop()`; returns why it stopped. Runs on the
        calling thread; KeyboardInterrupt propagates (after the view says stopped)."""
        try:
            if self._program is not None and self.interpreter is None:
                self.interpreter = self._make(self._program, self.observers)
                self._follow_pause(self.interpreter)
                self._publish()
            commands = self._commands
            # `free`: the pacing never waits (``--speed max``); it changes only by a command
            free = self._free()
            while True:
                if commands:  # not the usual case between two steps
                    self._apply_commands()
                    free = self._free()
                if self._stopping:
                    reason = self._stop_reason
                else:
                    should_stop = self.should_stop
                    reason = should_stop(self) if should_stop is not None else None
                if reason is not None:
                    self._stop_reason = reason
                    return reason
                interpreter = self.interpreter
                if interpreter is None or self._paused:
                    self._publish()
                    self._wait(IDLE_WAKE_S)  # applies the commands that come meanwhile
                    free = self._free()
                    continue
                if free and self.should_stop is None and self.between_steps is None and \
                        self._before_step is None:
                    self._run_free(interpreter)  # until a command comes or a breakpoint
                    continue
                # `tick()`: `step()` without its StepRecord, which nobody reads here
                self._take_step(interpreter, interpreter.tick)
                if not free:  # a pacing that may wait
                    wait = self.pacing.pace(self.backend.clock.now())
                    if wait > 0:
                        self._wait(wait)
                    free = self._free()  # commands applied meanwhile
        finally:
            self._stopping = True
            with self._submitting:
                self._ended.set()
            self._publish()
            self._fail_pending()

    def _free(self) -> bool:
        """Whether the pacing never waits (``--speed max``, a manual clock): read again
        after every command, since `set_delay` and `set_speed` change it."""
        return bool(getattr(self.pacing, "free", False))

    def _run_free(self, interpreter: Interpreter) -> None:
        """Steps of a run that nothing paces, asks before each step or runs between steps
        (``lrp run --speed max`` without ``--ticks``, ``--duration`` or ``--watch``), as
        `_take_step` takes them, until a command is queued (`stop()` among them) or a
        breakpoint pauses the run: the interpreter's `tick_until`, `tick()` written out in
        a loop with what never changes in it read once (the thread among them), since each
        line counts here.

        Its loop is ``while True`` with a test inside, not ``while not commands:``: CPython
        3.11 specialises a function's bytecode (attribute reads and stores, calls) only once
        it has warmed up, counted on entry and on an unconditional jump back; the
        conditional jump back of ``while not commands:`` does not count, so a loop entered
        once per run ran its every step unspecialised (about twice the instructions)."""
        # Nothing published and no clock read per step: `view()` and `busy_for_s()` work it
        # out on the reader's thread. A breakpoint that pauses the run queues a command.
        # The steps are the interpreter's to count meanwhile (`steps`).
        self._read_view = self._busy_seen = None
        self._counted = (self._counted[0], interpreter.step_count)
        self._running_free = True
        try:
            # `tick()` and the backend's `after_step` until a command comes, in a loop of
            # the interpreter's (`Interpreter.tick_until`: `tick` written out in it)
            interpreter.tick_until(self._commands, self.backend.after_step, self.step_ms)
        finally:  # a step cut short (Ctrl-C in a block) is not one the runner took
            self._counted = (self.steps - interpreter.cut_short, -1)
            self._publish(fresh=False)  # readers go back to the published view: a new one
            self._running_free = False
            self._read_view = self._busy_seen = None

    def _heard(self, event: RunEvent) -> None:
        """Everything the interpreter tells its subscribers: to the feed; a breakpoint
        record also means the interpreter may have paused itself: a command, so the loop
        looks at that between steps (rather than asking the interpreter after every step)."""
        self.feed.append(event)
        if event.kind == "breakpoint":
            self._put(self._follow_hit)

    @wants("breakpoint")
    def _heard_breakpoint(self, event: RunEvent) -> None:
        """Without a feed: only a breakpoint record is heard (see `_heard`)."""
        self._put(self._follow_hit)

    def _follow_hit(self, cancelled: bool) -> bool:
        """The command a breakpoint record queues: follow the interpreter if it paused."""
        interpreter = self.interpreter
        if not cancelled and interpreter is not None and interpreter.paused and \
                not self._paused:
            self._follow_pause(interpreter)
            self._publish()  # the exact view
        return True  # a pause ends a wait

    def _follow_pause(self, interpreter: Interpreter) -> None:
        """The interpreter paused itself (a breakpoint was hit): the run is paused."""
        if interpreter.paused and not self._paused:
            self._paused = True
            self._reset_rate()

    def _take_step(self, interpreter: Interpreter, step: Callable[[], T]) -> T:
        """One step of `interpreter` by `step` (its `tick` or, for the StepRecord, its
        `step`), running or paused: the loop of every ``--speed max`` run, so each line
        counts."""
        if self._before_step is not None:
            self._before_step()
        self._step_started = started = self._wall()
        try:
            record = step()
        finally:
            self._step_started = None
        self._counted = (self._counted[0] + 1, -1)
        self.backend.after_step(self.step_ms)
        if self.between_steps is not None:
            self.between_steps(self)
        if self._paused:
            self._publish()  # the exact view
        elif started - self._looked_at >= VIEW_LOOK_S:
            # Running: publish only when the interpreter published a new view (at most
            # every few ms), and look for one only every VIEW_LOOK_S, so a fast loop
            # neither builds nor looks for a view per step.
            self._looked_at = started
            if self._view.run is not interpreter.last_view():
                self._publish(fresh=False)
        return record

    def _apply_commands(self) -> bool:
        """Apply every queued command (those they queue too); True if one asked to end a
        wait."""
        commands = self._commands
        woken = False
        while commands:  # only this thread takes commands out
            woken = commands.popleft()(False) or woken
        return woken

    def _wait(self, seconds: float) -> None:
        """Wait up to `seconds`, applying commands as they come; a pacing or pause
        command ends the wait (so a long delay never holds a new one back)."""
        deadline = self._wall() + seconds
        if seconds >= IDLE_WAKE_S / 10:
            self._publish()  # a wait long enough to show the exact view meanwhile
        commands, arrived = self._commands, self._arrived
        while not self._stopping:
            if commands:
                if commands.popleft()(False):
                    return
                continue
            left = deadline - self._wall()
            if left <= 0:
                return
            arrived.clear()
            if not commands:  # none came between the look and the clear
                arrived.wait(left)

    def _fail_pending(self) -> None:
        commands = self._commands
        while commands:
            commands.popleft()(True)  # commands that came too late: their futures fail

    # -- commands, on the loop's thread ---------------------------------------------------

    def _default_make(self, program: Program, observers: Sequence[Observer]) -> Interpreter:
        interpreter = Interpreter(program, self.backend.bindings(), self.backend.clock,
                                  subscribers=observers)
        attach = getattr(self.backend, "attach", None)  # optional: backends holding handles
        if attach is not None:
            attach(interpreter)
        return interpreter

    def _require(self) -> Interpreter:
        if self.interpreter is None:
            raise RuntimeError("no program runs yet: the text has never parsed")
        return self.interpreter

    def _update(self, source: str | Program, filename: str, number: int) -> UpdateResult:
        self.last_update_number = number
        interpreter = self.interpreter
        if interpreter is not None:
            with self._around_update():
                result = interpreter.update(source)
        else:
            try:
                program = (source if isinstance(source, Program)
                           else link(parse(source, filename)))
            except LRPSyntaxError as error:
                return UpdateResult(False, error)
            self.interpreter = self._make(program, self.observers)
            result = UpdateResult(True, restarts=[("", "program", "the program started")],
                                  time=self.interpreter.time())
        if self.interpreter is not None:
            self._follow_pause(self.interpreter)
        self._publish()
        return result

    def _pause(self) -> None:
        self._paused = True
        self._reset_rate()
        if self.interpreter is not None:
            self.interpreter.pause()
        self._publish()

    def _resume(self) -> None:
        self._paused = False
        self._reset_rate()
        if self.interpreter is not None:
            self.interpreter.resume()
        rebase = getattr(self.pacing, "rebase", None)
        if rebase is not None:
            rebase()
        self._publish()

    def _step_paused(self) -> StepRecord:
        interpreter = self._require()
        if not self._paused:
            raise RuntimeError("step needs the run paused: pause it first")
        return self._take_step(interpreter, interpreter.step)

    def _set_pacing(self, name: str, value: float) -> None:
        if not hasattr(self.pacing, name):
            raise ValueError(f"this run's pacing has no {name.replace('_', ' ')}")
        setattr(self.pacing, name, value)
        self._publish()

    # -- publishing -----------------------------------------------------------------------

    def _delay(self) -> float:
        return float(getattr(self.pacing, "delay_ms", 0.0))

    def _speed(self) -> float:
        return float(getattr(self.pacing, "speed", float("inf")))

    def _rate(self) -> float:
        with self._rating:  # on the loop's thread, or a reader's (`view()`)
            now, steps_now = self._wall(), self.steps
            rates = self._rates
            if not rates or now - rates[-1][0] >= RATE_WINDOW_S / 4:
                rates.append((now, steps_now))
                while len(rates) > 1 and now - rates[0][0] > RATE_WINDOW_S:
                    rates.popleft()
            then, steps = rates[0]
        return (steps_now - steps) / (now - then) if now > then else 0.0

    def _reset_rate(self) -> None:
        with self._rating:
            self._rates.clear()

    def _publish(self, fresh: bool = True) -> None:
        """Publish the runner's view; `fresh` false (right after a step) takes the
        interpreter's last published view rather than building an exact one."""
        interpreter = self.interpreter
        if self._ended.is_set() or interpreter is None:
            status = STOPPED
        else:
            status = PAUSED if self._paused else RUNNING
        self._view = _runner_view((
            status,
            None if interpreter is None
            else interpreter.view() if fresh else interpreter.last_view(),
            self.steps,
            0.0 if status != RUNNING else self._rate(), self._delay(), self._speed(),
            self._stop_reason, self.last_update_number,
        ))
