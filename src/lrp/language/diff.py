"""Comparing two programs as sets of elements (paper section 4.1).

A program is a set of elements: global vars, machines, states, machine vars, events,
transitions and top-level spawns, each a typed `Element` keyed by a stable path from the
text. A changed element is one whose key stays while its content differs. Layout and
comments outside blocks are not part of any key or content, so they never count as changes.
"""

from __future__ import annotations

from dataclasses import dataclass

from .printer import format_item
from .syntax import Block, Machine, Program, Spawn, State

KINDS = ("var", "machine", "state", "event", "transition", "spawn")


@dataclass(frozen=True, slots=True)
class Element:
    """One element of a program: its kind, the machine it belongs to, and its name.

    `machine` is the path of the machine holding the element (``""`` for globals and
    top-level spawns); for a machine it is the path of the state it is nested in (``""``
    at top level). A transition's `name` is its canonical text (``#2`` for a repeat).
    ``str(element)`` is the stable key, e.g. ``state follower/moving``.
    """

    kind: str  # one of KINDS
    machine: str
    name: str

    @property
    def key(self) -> str:
        """The element's path: ``follower/moving``, ``follower:nobump``, ``g``."""
        kind, machine, name = self.kind, self.machine, self.name
        if not machine:
            return name
        if kind in ("state", "machine"):
            return f"{machine}/{name}"
        if kind == "transition":
            return f"{machine} {name}"
        return f"{machine}:{name}"  # var, event

    def __str__(self) -> str:
        return f"{self.kind} {self.key}"

    def sort_key(self) -> tuple[str, str]:
        return (self.kind, self.key)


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


def body_text(node: State | Machine) -> str:
    """The canonical text of a state or machine without its own name: what a rename keeps.

    Nested machines are part of it; layout and comments outside blocks are not.
    """
    text = format_item(node)
    keyword = "(state " if isinstance(node, State) else "(machine "
    return keyword + text[len(keyword) + len(node.name):]


def elements(program: Program) -> dict[Element, Content]:
    """Every element of the program with its content (None where the key is everything)."""
    found: dict[Element, Content] = {}
    for var in program.variables:
        found[Element("var", "", var.name)] = var.init.text
    for spawn in program.spawns:
        found.setdefault(Element("spawn", "", spawn.machine), spawn.state)
    for machine in program.machines:
        _machine_elements(machine, "", found)
    return found


def _machine_elements(machine: Machine, parent: str, found: dict[Element, Content]) -> None:
    path = machine.path
    found[Element("machine", parent, machine.name)] = None
    for state in machine.states:
        found[Element("state", path, state.name)] = state_content(state)
        for nested in state.machines:
            _machine_elements(nested, f"{path}/{state.name}", found)
    for var in machine.variables:
        found[Element("var", path, var.name)] = var.init.text
    for event in machine.events:
        found[Element("event", path, event.name)] = event.block.text
    counts: dict[str, int] = {}
    for transition in machine.transitions:
        text = transition.text()
        counts[text] = counts.get(text, 0) + 1
        suffix = f" #{counts[text]}" if counts[text] > 1 else ""
        found[Element("transition", path, f"{text}{suffix}")] = None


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
    order = Element.sort_key
    added = tuple(sorted((element for element in after if element not in before), key=order))
    removed = tuple(sorted((element for element in before if element not in after), key=order))
    changed = tuple(
        sorted(
            (element for element, content in after.items()
             if element in before and before[element] != content),
            key=order,
        )
    )
    return ProgramDiff(added, removed, changed, before, after)
