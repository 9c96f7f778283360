"""Whether a transition's trigger holds now (rules R4, R9, E1, E3).

A named event is found lexically (its own machine, then the enclosing ones) and runs in the
scope of the instance of the machine that declares it; its value is cached for the step per
that instance. `eps` always holds; `ontime` compares interpreter time since the source
state's entry with a literal or a variable read at every check.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..language.syntax import Block, Transition
from .index import ProgramIndex
from .instances import Instance
from .notices import Notices
from .records import NotificationKind as Kind
from .values import is_boolean, short_repr, timeout_ms

RunBlock = Callable[[Block, Instance, str], tuple[bool, Any]]


class Triggers:
    """Evaluates triggers for one interpreter: `run_block` runs (and reports) a block;
    `index` gives the index of the program version running now."""

    def __init__(self, index: Callable[[], ProgramIndex], run_block: RunBlock,
                 notices: Notices, now: Callable[[], float], globals_: dict[str, Any]) -> None:
        self._current_index = index
        self._run_block = run_block
        self._notices = notices
        self._now = now
        self._globals = globals_
        self._cache: dict[tuple[str, str], bool] = {}

    @property
    def index(self) -> ProgramIndex:
        """The index of the program running now (swapped by live updates)."""
        return self._current_index()

    def new_step(self) -> None:
        """Forget the events' values: each is evaluated at most once per instance per step."""
        self._cache = {}

    def holds(self, instance: Instance, transition: Transition) -> bool:
        """Does the transition fire now? A missing target or event never does (E1)."""
        if transition.target not in self.index.states[instance.machine.path]:
            self._notices.notify(
                Kind.MISSING_STATE, f"transition '{transition.label()}' goes to unknown state "
                f"'{transition.target}' of machine '{instance.machine.name}'", instance.path,
                transition.span, transition.target_span.line, transition.target_span.column,
            )
            return False
        kind = transition.kind
        if kind == "eps":
            return True
        if kind == "ontime":
            return self._timeout(instance, transition)
        trigger = transition.trigger
        if isinstance(trigger, Block):
            return self._condition(trigger, instance, "inline event")
        assert isinstance(trigger, str)
        return self._event(instance, transition, trigger)

    def _event(self, instance: Instance, transition: Transition, name: str) -> bool:
        resolved = self.index.resolve_event(instance.machine.path, name)
        owner = None
        if resolved is not None:
            for candidate in instance.lexical:  # the instance itself first: the usual case
                if candidate.machine.path == resolved[0]:
                    owner = candidate
                    break
        if resolved is None or owner is None:
            span = transition.trigger_span or transition.span
            self._notices.notify(
                Kind.MISSING_EVENT, f"transition '{transition.label()}' uses unknown event "
                f"'{name}'", instance.path, transition.span, span.line, span.column,
            )
            return False
        event = resolved[1]
        key = (owner.path, event.name)
        cached = self._cache.get(key)
        if cached is None:
            cached = self._condition(event.block, owner, f"event '{event.name}'")
            self._cache[key] = cached
        return cached

    def _condition(self, block: Block, instance: Instance, where: str) -> bool:
        """An event occurs iff its block gives a boolean true (E3: other values notify)."""
        ok, value = self._run_block(block, instance, where)
        if not ok:
            return False
        if is_boolean(value):
            self._notices.succeeded(block.span, instance.path)
            return bool(value)
        self._notices.notify(
            Kind.NOT_BOOLEAN, f"{where} is not a boolean: it gave {type(value).__name__} "
            f"{short_repr(value)}, so it does not occur", instance.path,
            block.span, block.span.line, block.span.column,
        )
        return False

    def _timeout(self, instance: Instance, transition: Transition) -> bool:
        """An ontime holds once its value in ms has passed since the state's entry."""
        trigger = transition.trigger
        site = transition.span
        span = transition.trigger_span or transition.span
        value: object = trigger
        if isinstance(trigger, str):
            for scope in (*instance.scopes, self._globals):
                if trigger in scope:
                    value = scope[trigger]
                    break
            else:
                self._notices.notify(
                    Kind.MISSING_VARIABLE, f"ontime of '{transition.label()}' reads unknown "
                    f"variable '{trigger}'", instance.path, site, span.line, span.column,
                )
                return False
        limit = timeout_ms(value)
        if limit is None:
            self._notices.notify(
                Kind.BAD_TIMEOUT, f"ontime of '{transition.label()}' needs a non-negative "
                f"number of ms, got {short_repr(value)}; it never fires", instance.path, site,
                span.line, span.column,
            )
            return False
        self._notices.succeeded(site, instance.path)
        return self._now() - instance.entered_at >= limit
