"""What a diagram shows of a program, independent of the drawing format.

`facts(program)` gathers, once: the machines to draw (all, or one machine and what is nested
in it), each transition's trigger label, the start states of spawns and where each spawn sits,
and what the checker greys (unreachable states, unused events, machines never spawned).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..language.check import check
from ..language.errors import Codes, Span
from ..language.syntax import Block, Machine, Program, Spawn, State, Transition, machines_within

MAX_LABEL = 32  # inline-event source shown on an edge, in characters


class UnknownMachine(ValueError):
    """``--machine PATH`` names no machine of the program."""


@dataclass(frozen=True, slots=True)
class SpawnMark:
    """A spawn of `machine` in start state `state`; `owner` is the (machine path, state name)
    whose onentry holds it, None at top level."""

    machine: str
    state: str
    owner: tuple[str, str] | None


@dataclass(slots=True)
class Facts:
    """Everything the renderers need, computed once from the program and its check."""

    program: Program
    roots: list[Machine]
    unreachable: set[tuple[str, str]] = field(default_factory=set)
    unused_events: set[tuple[str, str]] = field(default_factory=set)
    unspawned: set[str] = field(default_factory=set)
    spawns: list[SpawnMark] = field(default_factory=list)

    def drawn(self) -> list[Machine]:
        """Every machine drawn, outer before inner."""
        return machines_within(self.roots)

    def starts(self, machine: Machine) -> list[SpawnMark]:
        """The spawns that start `machine` (each start state once, in textual order)."""
        seen: set[str] = set()
        found = []
        for mark in self.spawns:
            if mark.machine == machine.path and mark.state not in seen:
                seen.add(mark.state)
                found.append(mark)
        return found


def facts(program: Program, machine: str | None = None) -> Facts:
    """The facts of `program`; with `machine` (a path such as ``follower/looking/lookalgo``,
    or a bare machine name when unique), only that machine and the machines nested in it."""
    every = program.all_machines()
    roots = list(program.machines)
    if machine is not None:
        roots = [m for m in every if m.path == machine] or [m for m in every if m.name == machine]
        if len(roots) != 1:
            known = ", ".join(m.path for m in every) or "none"
            what = "is ambiguous" if roots else "is not a machine of the program"
            raise UnknownMachine(f"--machine '{machine}' {what}; machines: {known}")
    found = Facts(program, roots)
    by_span = _name_spans(every)
    for diagnostic in check(program):
        where = by_span.get((diagnostic.line, diagnostic.column))
        if where is None:
            continue
        if diagnostic.code == Codes.UNREACHABLE_STATE:
            found.unreachable.add(where)
        elif diagnostic.code == Codes.UNUSED_EVENT:
            found.unused_events.add(where)
        elif diagnostic.code == Codes.UNSPAWNED_MACHINE:
            found.unspawned.add(where[0])
    found.spawns = list(_spawn_marks(program))
    return found


def _name_spans(machines: list[Machine]) -> dict[tuple[int, int], tuple[str, str]]:
    """Where each machine, state and event name starts, to match the checker's findings."""
    spans: dict[tuple[int, int], tuple[str, str]] = {}

    def add(span: Span | None, key: tuple[str, str]) -> None:
        if span is not None:
            spans[(span.line, span.column)] = key

    for machine in machines:
        add(machine.name_span, (machine.path, ""))
        for state in machine.states:
            add(state.name_span, (machine.path, state.name))
        for event in machine.events:
            add(event.name_span, (machine.path, event.name))
    return spans


def _spawn_marks(program: Program) -> list[SpawnMark]:
    """Every spawn, its machine name resolved lexically as the interpreter resolves it."""
    marks: list[SpawnMark] = []
    top = {m.name: m for m in program.machines}
    for spawn in program.spawns:
        if spawn.machine in top:
            marks.append(SpawnMark(top[spawn.machine].path, spawn.state, None))

    def visit(machine: Machine, scopes: list[dict[str, Machine]]) -> None:
        for state in machine.states:
            inner = [{m.name: m for m in state.machines}, *scopes]
            for item in state.onentry:
                if isinstance(item, Spawn):
                    target = next((s[item.machine] for s in inner if item.machine in s), None)
                    if target is not None:
                        owner = (machine.path, state.name)
                        marks.append(SpawnMark(target.path, item.state, owner))
            for nested in state.machines:
                visit(nested, inner)

    for machine in program.machines:
        visit(machine, [top])
    return marks


def trigger_label(transition: Transition) -> str:
    """What makes the transition fire: the event's name, the inline block's source
    (shortened), ``ontime 500``, or ``eps``."""
    trigger = transition.trigger
    if transition.kind == "eps":
        return "eps"
    if transition.kind == "ontime":
        return f"ontime {trigger}"
    if isinstance(trigger, Block):
        return shorten(f"[{' '.join(trigger.text.split())}]")
    return str(trigger)


def shorten(text: str, limit: int = MAX_LABEL) -> str:
    return text if len(text) <= limit else text[: limit - 2] + "…]"


def has_nested(state: State) -> bool:
    return bool(state.machines)
