"""The published picture of a run: an immutable value built between steps, read from any
thread without waiting.

The interpreter builds a `RunView` after every step, update, restart and variable change
and publishes it by replacing one attribute, so a reader (a UI, a bridge, `lrp.runtime.
runner`) never waits for a step, even one stuck in ``lrp.sleep(2)``. Variable values are
shallow copies: a list a block mutates later may show that change.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from ..language.syntax import Program
from .instances import Instance
from .values import timeout_ms

if TYPE_CHECKING:
    from .index import ProgramIndex

_EMPTY: Mapping[str, Any] = MappingProxyType({})


@dataclass(frozen=True, slots=True)
class TimerView:
    """An ``ontime`` transition whose source is active: `transition_id` is its position in
    its machine, `total_ms` the timeout now in force (None when not a valid number)."""

    transition_id: int
    label: str
    total_ms: float | None


@dataclass(frozen=True, slots=True)
class InstanceView:
    """One live instance as it was at the end of a step."""

    path: str
    machine: str
    state: str
    parent: str | None
    entered_ms: float
    last_transition: str | None
    variables: Mapping[str, Any]
    timers: tuple[TimerView, ...]

    @property
    def state_path(self) -> str:
        return f"{self.path}/{self.state}"

    @property
    def last_transition_ms(self) -> float | None:
        """When the last transition fired: it entered the active state."""
        return self.entered_ms if self.last_transition is not None else None


@dataclass(frozen=True, slots=True)
class RunView:
    """The run between two steps: what UIs show."""

    step: int
    time_ms: float
    paused: bool
    program: Program
    program_version: int
    instances: tuple[InstanceView, ...]
    globals: Mapping[str, Any]

    def active_states(self) -> list[str]:
        return [instance.state_path for instance in self.instances]

    def instance(self, path: str) -> InstanceView:
        for candidate in self.instances:
            if candidate.path == path:
                return candidate
        known = ", ".join(i.path for i in self.instances) or "none"
        raise KeyError(f"no live instance '{path}' (live instances: {known})")

    def variables(self, instance: str | None = None) -> dict[str, Any]:
        if instance is None:
            return dict(self.globals)
        return dict(self.instance(instance).variables)


def _timers(instance: Instance, index: ProgramIndex,
            globals_: Mapping[str, Any]) -> tuple[TimerView, ...]:
    candidates = index.candidates.get((instance.machine.path, instance.state.name), ())
    found: list[TimerView] = []
    for transition in candidates:
        if transition.kind != "ontime":
            continue
        value: object = transition.trigger
        if isinstance(value, str):
            value = next((scope[value] for scope in instance.scopes if value in scope),
                         globals_.get(value))
        position = next(i for i, t in enumerate(instance.machine.transitions)
                        if t is transition)
        found.append(TimerView(position, transition.label(instance.state.name),
                               timeout_ms(value)))
    return tuple(found)


def build_view(step: int, time_ms: float, paused: bool, program: Program, version: int,
               roots: list[Instance], globals_: Mapping[str, Any],
               index: ProgramIndex) -> RunView:
    """A view of the run now; called on the interpreter's thread between steps."""
    views: list[InstanceView] = []
    stack = list(reversed(roots))
    while stack:
        instance = stack.pop()
        owner = instance.owner
        views.append(InstanceView(
            instance.path, instance.machine.path, instance.state.name,
            owner.path if owner is not None else None, instance.entered_at,
            instance.last_transition,
            MappingProxyType(dict(instance.variables)) if instance.variables else _EMPTY,
            _timers(instance, index, globals_),
        ))
        stack.extend(reversed(instance.children))
    return RunView(step, time_ms, paused, program, version, tuple(views),
                   MappingProxyType(dict(globals_)))
