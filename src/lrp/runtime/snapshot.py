"""A JSON-ready picture of a run, for UIs and bridges: they read this, never internals."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..language.syntax import Block, Machine, Transition
from .values import json_value
from .view import InstanceView, RunView

if TYPE_CHECKING:
    from .interpreter import Interpreter

RECENT_NOTIFICATIONS = 20


def to_json(value: Any) -> Any:
    """A JSON-serialisable rendering of a variable's value, whatever it is (see `json_value`)."""
    return json_value(value)


def _transition(transition: Transition) -> dict[str, Any]:
    trigger = transition.trigger
    return {
        "kind": transition.kind, "name": transition.name, "label": transition.label(),
        "source": transition.source, "target": transition.target,
        "trigger": f"[{trigger.text}]" if isinstance(trigger, Block) else trigger,
        "line": transition.span.line,
    }


def _machine(machine: Machine) -> dict[str, Any]:
    return {
        "path": machine.path, "name": machine.name, "line": machine.span.line,
        "states": [
            {"name": s.name, "line": s.span.line, "machines": [m.path for m in s.machines]}
            for s in machine.states
        ],
        "variables": [v.name for v in machine.variables],
        "events": [e.name for e in machine.events],
        "transitions": [_transition(t) for t in machine.transitions],
    }


def _instance(instance: InstanceView, now: float) -> dict[str, Any]:
    return {
        "path": instance.path, "machine": instance.machine, "state": instance.state,
        "active_for_ms": now - instance.entered_ms,
        "last_transition": instance.last_transition,
        "variables": {name: to_json(value) for name, value in instance.variables.items()},
        "children": [],
    }


def take_snapshot(interpreter: Interpreter, view: RunView, structure: bool) -> dict[str, Any]:
    """The snapshot of `view` (nested instances rebuilt from their parents)."""
    now = view.time_ms
    program = view.program
    roots: list[dict[str, Any]] = []
    by_path: dict[str, dict[str, Any]] = {}
    for instance in view.instances:
        data = by_path[instance.path] = _instance(instance, now)
        parent = by_path.get(instance.parent) if instance.parent is not None else None
        (parent["children"] if parent is not None else roots).append(data)
    snapshot = {
        "time": now,
        "step": view.step,
        "paused": view.paused,
        "delay_ms": interpreter.delay_ms,
        "filename": program.filename,
        "program_version": view.program_version,
        "globals": {k: to_json(v) for k, v in view.globals.items()},
        "active_states": view.active_states(),
        "instances": roots,
        "notifications": [n.to_dict() for n in interpreter.notifications[-RECENT_NOTIFICATIONS:]],
    }
    if structure:
        snapshot["machines"] = [_machine(m) for m in program.all_machines()]
    return snapshot
