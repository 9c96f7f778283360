"""Whether a transition's trigger holds now (rules R4, R9, E1, E3), planned once per state.

A named event is found lexically (its own machine, then the enclosing ones) and runs in the
scope of the instance of the machine that declares it; its value is cached for the step per
that instance. `eps` always holds; `ontime` compares interpreter time since the source
state's entry with a literal or a variable read at every check.

What does not change while a program version runs (which candidates a state has, whether
their targets exist, which machine declares each event, the names blocks are reported
under) is worked out once per state and version (`StatePlan`), so a step only evaluates.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..language.syntax import Block, State, Transition
from .execution import BlockRunner
from .index import ProgramIndex
from .instances import Instance
from .notices import Notices
from .records import NotificationKind as Kind
from .values import is_boolean, short_repr, timeout_ms

# What a check does (the second item of a `Check`).
EPS, ONTIME, ONTIME_VARIABLE, INLINE, EVENT, OWN_EVENT, NO_TARGET, NO_EVENT = range(8)
#: (transition, what, data, where, simple): data is the inline block; the (declaring machine
#: path, event) of a named event; for OWN_EVENT (declared by the machine itself and named by
#: no other transition, so it is evaluated at most once per step without a cache) the
#: event; the literal limit of an ontime (ms, None when invalid) or its variable's name. `where`
#: names the block in notifications; `simple` says it runs in the kept namespace; `reads`,
#: when not None, that the compiled step (compiled.py) runs it in the exact-dict one with
#: these variables put in.
Check = tuple[Transition, int, Any, str, bool, Any]
_MISSING = object()


class StatePlan:
    """One state of one machine, as a step sees it: its candidate transitions in lexical
    order, prepared (`checks`), and its running block with the name it is reported under."""

    __slots__ = ("state", "generation", "checks", "running", "running_where",
                 "running_simple", "running_reads", "step")

    def __init__(self, state: State, generation: int, checks: tuple[Check, ...],
                 running_simple: bool,
                 running_reads: tuple[tuple[str, int], ...] | None = None) -> None:
        self.state = state
        self.generation = generation  # of the `Triggers` plans: valid while it is current
        self.checks = checks
        self.running = state.running
        self.running_where = f"running of state '{state.name}'"
        self.running_simple = running_simple
        self.running_reads = running_reads
        #: What a step does to an instance in this state: the plan compiled (compiled.py),
        #: when first needed.
        self.step: Callable[[Instance], None] | None = None


class Triggers:
    """Evaluates triggers for one interpreter: `blocks` runs (and reports) blocks; `index`
    gives the index of the program version running now (`new_version` says when it
    changes)."""

    def __init__(self, index: Callable[[], ProgramIndex], blocks: BlockRunner,
                 notices: Notices, now: Callable[[], float], globals_: dict[str, Any]) -> None:
        self._current_index = index
        self._blocks = blocks
        self._notices = notices
        self._now = now
        self._globals = globals_
        #: Events' values of this step, by (instance path, event): cleared by `new_step`
        #: (the interpreter skips that while it is empty).
        self.cache: dict[tuple[str, str], bool] = {}
        self._plans: dict[str, dict[str, StatePlan]] = {}
        self.generation = 0  # grows with every program version
        self._uses: dict[tuple[str, str], int] = {}  # (declaring machine, event): how often named

    @property
    def index(self) -> ProgramIndex:
        """The index of the program running now (swapped by live updates)."""
        return self._current_index()

    def new_version(self) -> None:
        """The program changed: plan every state afresh."""
        self._plans = {}
        self._uses = {}
        self.generation += 1

    def new_step(self) -> None:
        """Forget the events' values: each is evaluated at most once per instance per step."""
        self.cache = {}

    # -- planning --------------------------------------------------------------------------

    def plan_of(self, instance: Instance) -> StatePlan:
        """The plan of `instance`'s active state in the running version."""
        plan = instance.plan
        if plan is None or plan.state is not instance.state or plan.generation != \
                self.generation:
            plan = self.plan(instance.machine.path, instance.state, instance)
        return plan

    def plan(self, machine_path: str, state: State, instance: Instance) -> StatePlan:
        """The plan of `state` (of the machine at `machine_path`, laid out as `instance`,
        as every instance of that machine is) in the running version."""
        plans = self._plans.get(machine_path)
        if plans is None:
            plans = self._plans[machine_path] = {}
        plan = plans.get(state.name)
        if plan is None or plan.state is not state:
            plan = plans[state.name] = self._make_plan(machine_path, state, instance)
        return plan

    def _make_plan(self, machine_path: str, state: State, instance: Instance) -> StatePlan:
        index = self.index
        states = index.states.get(machine_path, {})
        checks: list[Check] = []
        for transition in index.candidates.get((machine_path, state.name), ()):
            checks.append(self._check(index, machine_path, states, transition, instance))
        running = state.running
        return StatePlan(state, self.generation, tuple(checks),
                         running is not None and self._blocks.simple(running.code),
                         None if running is None else self._blocks.reads(running.code,
                                                                         instance))

    def _check(self, index: ProgramIndex, machine_path: str, states: dict[str, State],
               transition: Transition, instance: Instance) -> Check:
        if transition.target not in states:
            return (transition, NO_TARGET, None, "", False, None)
        kind = transition.kind
        if kind == "eps":
            return (transition, EPS, None, "", False, None)
        trigger = transition.trigger
        if kind == "ontime":
            if isinstance(trigger, str):
                return (transition, ONTIME_VARIABLE, trigger, "", False, None)
            return (transition, ONTIME, timeout_ms(trigger), "", False, None)
        if isinstance(trigger, Block):
            return (transition, INLINE, trigger, "inline event",
                    self._blocks.simple(trigger.code), self._blocks.reads(trigger.code, instance))
        assert isinstance(trigger, str)
        resolved = index.resolve_event(machine_path, trigger)
        if resolved is None:
            return (transition, NO_EVENT, trigger, "", False, None)
        declarer, event = resolved
        where = f"event '{event.name}'"
        simple = self._blocks.simple(event.block.code)
        if declarer == machine_path and self._named(index, declarer, event.name) == 1:
            return (transition, OWN_EVENT, event, where, simple,
                    self._blocks.reads(event.block.code, instance))
        # A named event runs in the instance that declares it, laid out differently: the
        # cached value is computed in the kept namespace.
        return (transition, EVENT, resolved, where, simple, None)

    def _named(self, index: ProgramIndex, declarer: str, name: str) -> int:
        """How many transitions name the event `name` of the machine at `declarer` (its own
        and those of the machines nested in it that do not declare one of that name)."""
        key = (declarer, name)
        count = self._uses.get(key)
        if count is None:
            count = 0
            nested = declarer + "/"
            for path, machine in index.machines.items():
                if path != declarer and not path.startswith(nested):
                    continue
                for transition in machine.transitions:
                    if transition.kind in ("on", "wildcard") and transition.trigger == name:
                        resolved = index.resolve_event(path, name)
                        count += resolved is not None and resolved[0] == declarer
            self._uses[key] = count
        return count

    # -- evaluating ------------------------------------------------------------------------

    def first(self, instance: Instance, checks: tuple[Check, ...]) -> Transition | None:
        """The first of `checks` whose trigger holds now, or None (E1: a missing target or
        event never does)."""
        for check in checks:
            transition, what, data, where, simple, reads = check
            if what == OWN_EVENT:  # the usual case: `_condition`, written out
                block = data.block
                if simple:
                    ok, value = self._blocks.run_kept(block, instance, where)
                else:
                    ok, value = self._blocks.run(block, instance, where)
                if not ok:
                    continue
                if value is True or value is False:
                    if self._notices.reported:
                        self._notices.succeeded(block.span, instance.path)
                    if value:
                        return transition
                elif self.judge(block, instance, where, value):
                    return transition
            elif what == EVENT:
                if self._event(instance, check):
                    return transition
            elif what == ONTIME_VARIABLE:
                for scope in instance.scopes:  # `_read`, written out for the usual case
                    limit = scope.get(data, _MISSING)
                    if limit is not _MISSING:
                        break
                else:
                    limit = _MISSING
                if (type(limit) is float or type(limit) is int) and 0 <= limit <= 1e300:
                    if self._notices.reported:
                        self._notices.succeeded(transition.span, instance.path)
                    if self._now() - instance.entered_at >= limit:
                        return transition
                    continue
                limit = self._read(instance, transition, data)
                if limit is not None and self._elapsed(instance, transition, limit):
                    return transition
            elif what == ONTIME:
                if data is None:
                    self._bad_timeout(instance, transition, transition.trigger)
                elif self._elapsed(instance, transition, data):
                    return transition
            elif what == INLINE:
                if self._condition(data, instance, where, simple):
                    return transition
            elif what == EPS:
                return transition
            elif what == NO_TARGET:
                self._notices.notify(
                    Kind.MISSING_STATE, f"transition '{transition.label()}' goes to unknown "
                    f"state '{transition.target}' of machine '{instance.machine.name}'",
                    instance.path, transition.span, transition.target_span.line,
                    transition.target_span.column,
                )
            else:
                self._missing_event(instance, transition, data)
        return None

    def _event(self, instance: Instance, check: Check) -> bool:
        transition, _, (declarer, event), where, simple, _ = check
        owner = instance if instance.machine.path == declarer else None  # the usual case
        if owner is None:
            for candidate in instance.enclosing:
                if candidate.machine.path == declarer:
                    owner = candidate
                    break
        if owner is None:
            self._missing_event(instance, transition, event.name)
            return False
        key = (owner.path, event.name)
        cached = self.cache.get(key)
        if cached is None:
            cached = self.cache[key] = self._condition(event.block, owner, where, simple)
        return cached

    def _missing_event(self, instance: Instance, transition: Transition, name: str) -> None:
        span = transition.trigger_span or transition.span
        self._notices.notify(
            Kind.MISSING_EVENT, f"transition '{transition.label()}' uses unknown event "
            f"'{name}'", instance.path, transition.span, span.line, span.column,
        )

    def _condition(self, block: Block, instance: Instance, where: str, simple: bool) -> bool:
        """An event occurs iff its block gives a boolean true (E3: other values notify)."""
        if simple:
            ok, value = self._blocks.run_kept(block, instance, where)
        else:
            ok, value = self._blocks.run(block, instance, where)
        return ok and self.judge(block, instance, where, value)

    def judge(self, block: Block, instance: Instance, where: str, value: object) -> bool:
        """Does an event that gave `value` occur? A boolean is a success (E3)."""
        if value is True or value is False or is_boolean(value):
            if self._notices.reported:
                self._notices.succeeded(block.span, instance.path)
            return bool(value)
        self._notices.notify(
            Kind.NOT_BOOLEAN, f"{where} is not a boolean: it gave {type(value).__name__} "
            f"{short_repr(value)}, so it does not occur", instance.path,
            block.span, block.span.line, block.span.column,
        )
        return False

    def _read(self, instance: Instance, transition: Transition, name: str) -> float | None:
        """The limit (ms) an ontime's variable gives now; None, once reported, when there
        is no such variable or its value is not a duration (E3)."""
        for scope in instance.scopes:
            value = scope.get(name, _MISSING)
            if value is not _MISSING:
                break
        else:
            value = self._globals.get(name, _MISSING)
        if value is _MISSING:
            span = transition.trigger_span or transition.span
            self._notices.notify(
                Kind.MISSING_VARIABLE, f"ontime of '{transition.label()}' reads unknown "
                f"variable '{name}'", instance.path, transition.span, span.line, span.column,
            )
            return None
        limit = timeout_ms(value)
        if limit is None:
            self._bad_timeout(instance, transition, value)
        return limit

    def _elapsed(self, instance: Instance, transition: Transition, limit: float) -> bool:
        """An ontime holds once its limit in ms has passed since the state's entry."""
        if self._notices.reported:
            self._notices.succeeded(transition.span, instance.path)
        return self._now() - instance.entered_at >= limit

    def _bad_timeout(self, instance: Instance, transition: Transition, value: object) -> None:
        span = transition.trigger_span or transition.span
        self._notices.notify(
            Kind.BAD_TIMEOUT, f"ontime of '{transition.label()}' needs a non-negative "
            f"number of ms, got {short_repr(value)}; it never fires", instance.path,
            transition.span, span.line, span.column,
        )
