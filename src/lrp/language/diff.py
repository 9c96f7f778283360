"""Comparing two programs as sets of elements (paper section 4.1).

A program is a set of elements: global vars, machines, states, machine vars, events,
transitions and top-level spawns, each keyed by a stable path from the text. A changed
element is one whose key stays while its content differs. Layout and comments outside
blocks are not part of any key or content, so they never count as changes.
"""

from __future__ import annotations

from dataclasses import dataclass

from .syntax import Block, Machine, Program, Spawn, State


@dataclass(frozen=True, slots=True, order=True)
class Element:
    """One element of a program: its kind and its stable key, e.g. ``state follower/moving``."""

    kind: str  # "var", "machine", "state", "event", "transition", "spawn"
    key: str

    def __str__(self) -> str:
        return f"{self.kind} {self.key}"


@dataclass(frozen=True, slots=True)
class StateContent:
    onentry: tuple[str, ...]
    running: str | None
    onexit: str | None


Content = str | StateContent | None


def _entry_text(item: Block | Spawn) -> str:
    if isinstance(item, Spawn):
        return f"(spawn {item.machine} {item.state})"
    return f"[{item.text}]"


def state_content(state: State) -> StateContent:
    return StateContent(
        tuple(_entry_text(item) for item in state.onentry),
        state.running.text if state.running else None,
        state.onexit.text if state.onexit else None,
    )


def elements(program: Program) -> dict[Element, Content]:
    """Every element of the program with its content (None where the key is everything)."""
    found: dict[Element, Content] = {}
    for var in program.variables:
        found[Element("var", var.name)] = var.init.text
    for spawn in program.spawns:
        found.setdefault(Element("spawn", spawn.machine), spawn.state)
    for machine in program.all_machines():
        _machine_elements(machine, found)
    return found


def _machine_elements(machine: Machine, found: dict[Element, Content]) -> None:
    path = machine.path
    found[Element("machine", path)] = None
    for state in machine.states:
        found[Element("state", f"{path}/{state.name}")] = state_content(state)
    for var in machine.variables:
        found[Element("var", f"{path}:{var.name}")] = var.init.text
    for event in machine.events:
        found[Element("event", f"{path}:{event.name}")] = event.block.text
    counts: dict[str, int] = {}
    for transition in machine.transitions:
        text = transition.text()
        counts[text] = counts.get(text, 0) + 1
        suffix = f" #{counts[text]}" if counts[text] > 1 else ""
        found[Element("transition", f"{path} {text}{suffix}")] = None


@dataclass(frozen=True, slots=True)
class ProgramDiff:
    """What changed between two programs; `changed` elements kept their key."""

    added: tuple[Element, ...]
    removed: tuple[Element, ...]
    changed: tuple[Element, ...]
    old: dict[Element, Content]
    new: dict[Element, Content]

    @property
    def empty(self) -> bool:
        return not (self.added or self.removed or self.changed)


def diff(old: Program, new: Program) -> ProgramDiff:
    """The elements added, removed and changed from `old` to `new`."""
    return diff_elements(elements(old), elements(new))


def diff_elements(before: dict[Element, Content], after: dict[Element, Content]) -> ProgramDiff:
    """`diff` for element sets already computed (an interpreter keeps its program's)."""
    added = tuple(sorted(element for element in after if element not in before))
    removed = tuple(sorted(element for element in before if element not in after))
    changed = tuple(
        sorted(
            element for element, content in after.items()
            if element in before and before[element] != content
        )
    )
    return ProgramDiff(added, removed, changed, before, after)
