"""The always-on interpreter: one program value, one run, stepped between live edits.

The semantics of a step, stated once (see docs/semantics.md): the root instances are
processed in spawn order. Processing an instance inspects, in lexical order, the transitions
of its machine whose source is the active state together with its wildcard transitions; the
first whose trigger holds fires (exit the active state, children first, deepest first, then
its onexit; record the transition; enter the target: timer, then onentry items in order),
and nothing more of that instance happens in this step. When none fires, the active state's
running block runs, then its child instances are processed in spawn order. Program errors
never stop a step: they become notifications.
"""

from __future__ import annotations

import threading
import time as _time
from collections.abc import Callable, Mapping
from typing import Any

from ..language.diff import Content, Element
from ..language.parser import parse
from ..language.syntax import Block, Program, Spawn, State, Transition
from .clock import Clock, MonotonicClock
from .evaluator import Evaluator, locate
from .index import ProgramIndex
from .instances import Instance, lexical_owners
from .records import Notification, NotificationKind, Record, StepRecord, UpdateResult
from .time_control import TimeControl

Kind = NotificationKind
Observer = Callable[[Any], None]
MAX_NOTIFICATIONS = 1000


def is_boolean(value: object) -> bool:
    """Python `bool` or a numpy boolean (checked without importing numpy)."""
    kind = type(value)
    return kind is bool or (kind.__module__ == "numpy" and kind.__name__ in ("bool_", "bool"))


def is_timeout(value: object) -> bool:
    """A non-negative real number that is not a bool."""
    if isinstance(value, bool) or is_boolean(value):
        return False
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
    return number >= 0 and not isinstance(value, str)


class Helper:
    """The `lrp` object every block sees: `lrp.sleep(seconds)` and `lrp.now()` (ms)."""

    def __init__(self, interpreter: Interpreter) -> None:
        self._interpreter = interpreter

    def sleep(self, seconds: float) -> None:
        """Block the interpreter for `seconds` of interpreter time (the paper's delaySec:)."""
        if isinstance(seconds, bool) or not isinstance(seconds, int | float) or seconds < 0:
            raise ValueError(f"lrp.sleep() needs a non-negative number of seconds, got {seconds!r}")
        evaluator = self._interpreter._evaluator
        started = evaluator.timer()
        self._interpreter.clock.sleep(seconds * 1000.0)
        evaluator.slept_ms += (evaluator.timer() - started) * 1000.0

    def now(self) -> float:
        """Interpreter time in milliseconds."""
        return self._interpreter.time()

    def __repr__(self) -> str:
        return "<lrp helper: sleep(seconds), now()>"


class Interpreter:
    """Runs an LRP program; constructing one starts it (initialises globals, runs spawns).

    Public methods are safe to call from any thread: they are applied between steps.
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
    ) -> None:
        if isinstance(program, str):
            program = parse(program, filename)
        self.clock: Clock = clock if clock is not None else MonotonicClock()
        self._lock = threading.RLock()
        self._observers: list[Observer] = []
        self._times = TimeControl(self.clock)
        self.notifications: list[Notification] = []
        self._reported: dict[object, set[str]] = {}
        self._step_records: list[Record | Notification] | None = None
        self._event_cache: dict[tuple[str, str], bool] = {}
        self._stopping = threading.Event()
        self._running = False
        self.step_count = 0
        self.helper = Helper(self)
        self._evaluator = Evaluator(
            {"lrp": self.helper, **(bindings or {})}, timer, slow_block_ms, program.filename
        )
        self._set_program(program)
        self.roots: list[Instance] = []
        self._start()

    # -- program and time ----------------------------------------------------------------

    @property
    def program(self) -> Program:
        return self._program

    def _set_program(self, program: Program) -> None:
        self._program = program
        self._elements: dict[Element, Content] | None = None  # for diffs, computed on demand
        self._index = ProgramIndex(program)
        self._evaluator.filename = program.filename
        self._reported.clear()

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
        if value < 0:
            raise ValueError(f"delay_ms must be >= 0, got {value}")
        self._times.delay_ms = float(value)

    # -- observers and notifications -----------------------------------------------------

    def subscribe(self, callback: Observer) -> Callable[[], None]:
        """Call `callback` with every Record, Notification and UpdateResult as it happens.

        Callbacks run on the interpreter's thread between or inside steps: keep them cheap
        (hand the record to a queue). Returns a function that unsubscribes.
        """
        with self._lock:
            self._observers.append(callback)

        def unsubscribe() -> None:
            with self._lock:
                if callback in self._observers:
                    self._observers.remove(callback)

        return unsubscribe

    def _emit(self, record: Record | Notification | UpdateResult) -> None:
        if self._step_records is not None and not isinstance(record, UpdateResult):
            self._step_records.append(record)
        for observer in tuple(self._observers):
            try:
                observer(record)
            except Exception as error:  # an observer's bug must not stop the robot
                if not isinstance(record, Notification):
                    self._notify(
                        Kind.SUBSCRIBER, f"subscriber {observer!r} raised "
                        f"{type(error).__name__}: {error}", "", ("subscriber", id(observer)),
                    )

    def _notify(
        self, kind: str, message: str, path: str, site: object,
        line: int | None = None, column: int | None = None, severity: str = "error",
    ) -> None:
        """Report a problem once per (program element, kind) until it changes or succeeds."""
        kinds = self._reported.setdefault(site, set())
        if kind in kinds:
            return
        kinds.add(kind)
        notification = Notification(kind, message, path, line, column, self.time(), severity)
        self.notifications.append(notification)
        if len(self.notifications) > MAX_NOTIFICATIONS:
            del self.notifications[: len(self.notifications) - MAX_NOTIFICATIONS]
        self._emit(notification)

    def _succeeded(self, site: object) -> None:
        """The element at `site` worked: its errors may be reported again (slowness stays)."""
        kinds = self._reported.get(site)
        if kinds:
            if Kind.SLOW_BLOCK in kinds:
                self._reported[site] = {Kind.SLOW_BLOCK}
            else:
                del self._reported[site]

    # -- running blocks ------------------------------------------------------------------

    def _run_block(self, block: Block, instance: Instance | None, where: str) -> tuple[bool, Any]:
        """Run a block in an instance's scope (globals only for None); report failures."""
        scopes = instance.scopes if instance is not None else []
        value, failure, spent = self._evaluator.run(block, scopes)
        path = instance.path if instance is not None else ""
        site = block.span
        if spent > self._evaluator.slow_block_ms:
            self._notify(
                Kind.SLOW_BLOCK,
                f"slow block: {where} took {spent:.0f} ms "
                f"(budget {self._evaluator.slow_block_ms:.0f} ms)",
                path, site, block.span.line, block.span.column, severity="warning",
            )
        if failure is None:
            return True, value
        line, column = locate(failure, block, self._program.filename)
        kind = Kind.UNKNOWN_NAME if isinstance(failure, NameError) else Kind.EXCEPTION
        message = f"{type(failure).__name__}: {failure} (in {where})"
        self._notify(kind, message, path, site, line, column)
        return False, None

    def _init_variables(self, variables: tuple[Any, ...], instance: Instance | None,
                        target: dict[str, Any], where: str) -> None:
        for var in variables:
            where_var = f"initialiser of var '{var.name}'{where}"
            ok, value = self._run_block(var.init, instance, where_var)
            target[var.name] = value
            if ok:
                self._succeeded(var.init.span)

    # -- lifecycle -----------------------------------------------------------------------

    def _start(self) -> None:
        """R5: initialise globals, then run each top-level spawn in order."""
        self._evaluator.globals.clear()
        self._init_variables(self._program.variables, None, self._evaluator.globals, "")
        self.roots = []
        for spawn in self._program.spawns:
            self._spawn_root(spawn)

    def _spawn_root(self, spawn: Spawn) -> None:
        machine = self._index.top_machines.get(spawn.machine)
        site = spawn.span
        if machine is None:
            self._notify(
                Kind.MISSING_MACHINE, f"spawn of unknown machine '{spawn.machine}'", "",
                site, spawn.machine_span.line, spawn.machine_span.column,
            )
            return
        if any(root.machine.path == machine.path for root in self.roots):
            self._notify(
                Kind.DUPLICATE_SPAWN, f"machine '{spawn.machine}' is already spawned at top "
                "level; this second spawn is ignored", "", site, spawn.span.line, spawn.span.column,
            )
            return
        self._spawn(spawn, machine, None, site)

    def _spawn(self, spawn: Spawn, machine: Any, owner: Instance | None, site: object) -> None:
        start = self._index.states[machine.path].get(spawn.state)
        prefix = f"{owner.state_path}/" if owner is not None else ""
        if start is None:
            self._notify(
                Kind.MISSING_STATE, f"spawn of machine '{machine.name}' in unknown start state "
                f"'{spawn.state}'", owner.path if owner else "", site,
                spawn.state_span.line, spawn.state_span.column,
            )
            return
        enclosing = self._index.enclosing_machines(machine.path)[1:]
        instance = Instance(f"{prefix}{machine.name}", machine, owner,
                            lexical_owners(owner, enclosing))
        (owner.children if owner is not None else self.roots).append(instance)
        self._emit(Record("spawn", self.time(), instance.path, state=start.name))
        self._init_variables(machine.variables, instance, instance.variables,
                             f" of machine '{machine.name}'")
        self._enter(instance, start)

    def _enter(self, instance: Instance, state: State) -> None:
        """R6: the state becomes active, its timer starts, its onentry items run in order."""
        instance.state = state
        instance.entered_at = self.time()
        self._emit(Record("enter", instance.entered_at, instance.path, state=state.name))
        for item in state.onentry:
            if isinstance(item, Block):
                ok, _ = self._run_block(item, instance, f"onentry of state '{state.name}'")
                if ok:
                    self._succeeded(item.span)
                continue
            site = item.span
            machine = self._index.resolve_spawn(instance.machine.path, state, item.machine)
            if machine is None:
                self._notify(
                    Kind.MISSING_MACHINE, f"spawn of unknown machine '{item.machine}' (not in "
                    f"scope of state '{state.name}')", instance.path, site,
                    item.machine_span.line, item.machine_span.column,
                )
            elif any(child.machine.path == machine.path for child in instance.children):
                self._notify(
                    Kind.DUPLICATE_SPAWN, f"machine '{item.machine}' already runs in state "
                    f"'{state.name}'; this spawn is ignored", instance.path, site,
                    item.span.line, item.span.column,
                )
            else:
                self._spawn(item, machine, instance, site)

    def _exit(self, instance: Instance) -> None:
        """R7: stop child instances (reverse spawn order, deepest first), then onexit."""
        for child in reversed(instance.children):
            self._exit(child)
            self._emit(Record("stop", self.time(), child.path))
        instance.children = []
        state = instance.state
        if state.onexit is not None:
            ok, _ = self._run_block(state.onexit, instance, f"onexit of state '{state.name}'")
            if ok:
                self._succeeded(state.onexit.span)
        self._emit(Record("exit", self.time(), instance.path, state=state.name))

    def _stop_root(self, root: Instance) -> None:
        self._exit(root)
        self.roots.remove(root)
        self._emit(Record("stop", self.time(), root.path))

    def _restart(self, reason: str) -> None:
        """Discard every instance without exit actions, then start afresh."""
        self.roots = []
        self._emit(Record("restart", self.time(), "", message=reason))
        self._start()

    # -- one step ------------------------------------------------------------------------

    def step(self) -> StepRecord:
        """One interpretation step (R8). While paused, it counts as one step period."""
        with self._lock:
            records: list[Record | Notification] = []
            self._step_records = records
            self._event_cache = {}
            try:
                with self._times.stepping():
                    for root in tuple(self.roots):
                        self._process(root)
            finally:
                self._step_records = None
            self.step_count += 1
            return StepRecord(self.step_count, self.time(), tuple(records))

    def _process(self, instance: Instance) -> None:
        machine_path = instance.machine.path
        state = instance.state
        for transition in self._index.candidates.get((machine_path, state.name), ()):
            if self._triggers(instance, transition):
                self._fire(instance, transition)
                return
        running = state.running
        if running is not None:
            ok, _ = self._run_block(running, instance, f"running of state '{state.name}'")
            if ok:
                self._succeeded(running.span)
        for child in tuple(instance.children):
            self._process(child)

    def _fire(self, instance: Instance, transition: Transition) -> None:
        source = instance.state.name
        target = self._index.states[instance.machine.path][transition.target]
        self._exit(instance)
        label = transition.label(source)
        instance.last_transition = label
        self._emit(Record("transition", self.time(), instance.path, name=label,
                          source=source, target=target.name))
        self._enter(instance, target)

    def _triggers(self, instance: Instance, transition: Transition) -> bool:
        """R9 and E1/E3: does the transition's trigger hold now?"""
        site = transition.span
        if transition.target not in self._index.states[instance.machine.path]:
            self._notify(
                Kind.MISSING_STATE, f"transition '{transition.label()}' goes to unknown state "
                f"'{transition.target}' of machine '{instance.machine.name}'", instance.path,
                site, transition.target_span.line, transition.target_span.column,
            )
            return False
        kind = transition.kind
        if kind == "eps":
            return True
        if kind == "ontime":
            return self._timeout(instance, transition, site)
        trigger = transition.trigger
        if isinstance(trigger, Block):
            return self._condition(trigger, instance, "inline event")
        assert isinstance(trigger, str)
        resolved = self._index.resolve_event(instance.machine.path, trigger)
        if resolved is None:
            span = transition.trigger_span or transition.span
            self._notify(
                Kind.MISSING_EVENT, f"transition '{transition.label()}' uses unknown event "
                f"'{trigger}'", instance.path, site, span.line, span.column,
            )
            return False
        owner_path, event = resolved
        owner = next(i for i in instance.lexical if i.machine.path == owner_path)
        key = (owner.path, event.name)
        cached = self._event_cache.get(key)
        if cached is None:
            cached = self._condition(event.block, owner, f"event '{event.name}'")
            self._event_cache[key] = cached
        return cached

    def _condition(self, block: Block, instance: Instance, where: str) -> bool:
        """An event occurs iff its block gives a boolean true (E3: other values notify)."""
        ok, value = self._run_block(block, instance, where)
        if not ok:
            return False
        if is_boolean(value):
            self._succeeded(block.span)
            return bool(value)
        self._notify(
            Kind.NOT_BOOLEAN, f"{where} is not a boolean: it gave {type(value).__name__} "
            f"{_short_repr(value)}, so it does not occur", instance.path,
            block.span, block.span.line, block.span.column,
        )
        return False

    def _timeout(self, instance: Instance, transition: Transition, site: object) -> bool:
        trigger = transition.trigger
        span = transition.trigger_span or transition.span
        if isinstance(trigger, str):
            for scope in (*instance.scopes, self._evaluator.globals):
                if trigger in scope:
                    value = scope[trigger]
                    break
            else:
                self._notify(
                    Kind.MISSING_VARIABLE, f"ontime of '{transition.label()}' reads unknown "
                    f"variable '{trigger}'", instance.path, site, span.line, span.column,
                )
                return False
        else:
            value = trigger
        if not is_timeout(value):
            self._notify(
                Kind.BAD_TIMEOUT, f"ontime of '{transition.label()}' needs a non-negative "
                f"number of ms, got {_short_repr(value)}; it never fires", instance.path, site,
                span.line, span.column,
            )
            return False
        self._succeeded(site)
        return bool(self.time() - instance.entered_at >= value)

    # -- running continuously ------------------------------------------------------------

    def run(self, delay_ms: float | None = None, *, steps: int | None = None) -> None:
        """Step until `stop()` (or `steps` steps), waiting `delay_ms` between steps.

        The delay is spent on the interpreter's clock, so a ManualClock just advances. While
        paused, no steps are taken and the loop waits.
        """
        if delay_ms is not None:
            self.delay_ms = delay_ms
        self._stopping.clear()
        self._running = True
        taken = 0
        try:
            while not self._stopping.is_set() and (steps is None or taken < steps):
                if self.paused:
                    self._stopping.wait(0.02)
                    continue
                self.step()
                taken += 1
                self._times.wait_delay(self._stopping)
        finally:
            self._running = False

    def stop(self) -> None:
        """Make a `run()` loop return after its current step."""
        self._stopping.set()

    def pause(self) -> None:
        """Stop stepping in `run()`; interpreter time stands still while paused."""
        with self._lock:
            self._times.pause()

    def resume(self) -> None:
        with self._lock:
            self._times.resume()

    def restart(self) -> None:
        """Start the program from scratch: instances discarded without exit actions."""
        with self._lock:
            self._reported.clear()
            self._restart("restart requested")

    # -- live update ---------------------------------------------------------------------

    def update(self, source: str | Program) -> UpdateResult:
        """Replace the program while it runs, between steps; see docs/live-updates.md."""
        from .live import apply_update

        with self._lock:
            result = apply_update(self, source)
            self._emit(result)
            return result

    # -- inspection ----------------------------------------------------------------------

    def instances(self) -> list[Instance]:
        with self._lock:
            return [instance for root in self.roots for instance in root.walk()]

    def instance(self, path: str) -> Instance:
        for candidate in self.instances():
            if candidate.path == path:
                return candidate
        known = ", ".join(i.path for i in self.instances()) or "none"
        raise KeyError(f"no live instance '{path}' (live instances: {known})")

    def active_states(self) -> list[str]:
        """Paths of the active states, outer before inner: ``["follower/looking", ...]``."""
        return [instance.state_path for instance in self.instances()]

    def variables(self, instance: str | None = None) -> dict[str, Any]:
        """The globals, or the variables of one instance (its own, not inherited)."""
        with self._lock:
            if instance is None:
                return dict(self._evaluator.globals)
            return dict(self.instance(instance).variables)

    def set_variable(self, name: str, value: Any, *, instance: str | None = None) -> None:
        """Set a global (or, with `instance`, a machine variable) between steps."""
        with self._lock:
            if instance is None:
                scope = self._evaluator.globals
            else:
                scope = self.instance(instance).variables
            if name not in scope:
                where = "global" if instance is None else f"variable of instance '{instance}'"
                known = ", ".join(scope) or "none"
                raise KeyError(f"no {where} '{name}' (known: {known})")
            scope[name] = value

    def last_transition(self, instance: str) -> str | None:
        """The label of the last transition that fired in an instance, or None."""
        return self.instance(instance).last_transition

    def snapshot(self) -> dict[str, Any]:
        """The full runtime state as JSON-ready data, for UIs."""
        from .snapshot import take_snapshot

        with self._lock:
            return take_snapshot(self)


def _short_repr(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
