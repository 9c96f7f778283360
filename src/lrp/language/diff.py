"""Comparing two programs as sets of elements (paper section 4.1).

A program is a set of elements: global vars, machines, states, machine vars, events,
transitions and top-level spawns, each a typed `Element` keyed by a stable path from the
text. A changed element is one whose key stays while its content differs. Layout and
comments outside blocks are not part of any key or content, so they never count as changes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from .positions import same_node, same_nodes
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
    _transition_elements(machine, found)


def _transition_elements(machine: Machine, found: dict[Element, Content]) -> None:
    path = machine.path
    counts: dict[str, int] = {}
    for transition in machine.transitions:
        text = transition.text()
        counts[text] = counts.get(text, 0) + 1
        suffix = f" #{counts[text]}" if counts[text] > 1 else ""
        found[Element("transition", path, f"{text}{suffix}")] = None


class Contents(Mapping[Element, Content]):
    """The elements of one program as a read-only mapping to their contents, answered from
    the syntax tree on demand (looking one element up does not compute them all)."""

    def __init__(self, program: Program) -> None:
        self.program = program
        self._machines: dict[str, Machine] | None = None
        self._states: dict[str, dict[str, State]] = {}
        self._all: dict[Element, Content] | None = None

    def _machine(self, path: str) -> Machine | None:
        if self._machines is None:
            self._machines = {machine.path: machine for machine in self.program.all_machines()}
        return self._machines.get(path)

    def _find(self, element: Element) -> tuple[bool, Content]:
        kind, name = element.kind, element.name
        if kind == "var" and not element.machine:
            return _named(self.program.variables, name, lambda var: var.init.text)
        if kind == "spawn":
            return _named(self.program.spawns, name, lambda spawn: spawn.state, "machine")
        if kind == "machine":
            machine = self._machine(element.key)
            return machine is not None, None
        machine = self._machine(element.machine)
        if machine is None:
            return False, None
        if kind == "state":
            states = self._states.get(machine.path)
            if states is None:
                states = self._states[machine.path] = {s.name: s for s in machine.states}
            state = states.get(name)
            return (True, state_content(state)) if state is not None else (False, None)
        if kind == "var":
            return _named(machine.variables, name, lambda var: var.init.text)
        if kind == "event":
            event = machine.event(name)
            return (True, event.block.text) if event is not None else (False, None)
        return element in self._everything(), None

    def _everything(self) -> dict[Element, Content]:
        if self._all is None:
            self._all = elements(self.program)
        return self._all

    def __contains__(self, element: object) -> bool:
        return isinstance(element, Element) and self._find(element)[0]

    def __getitem__(self, element: Element) -> Content:
        found, content = self._find(element)
        if not found:
            raise KeyError(element)
        return content

    def __iter__(self) -> Iterator[Element]:
        return iter(self._everything())

    def __len__(self) -> int:
        return len(self._everything())


def _named(items: Iterable[Any], name: str, content: Callable[[Any], Content],
           attribute: str = "name") -> tuple[bool, Content]:
    for item in items:
        if getattr(item, attribute) == name:
            return True, content(item)
    return False, None


@dataclass(frozen=True, slots=True)
class ProgramDiff:
    """What changed between two programs; `changed` elements kept their key. `old` and
    `new` map each program's elements to their contents."""

    added: tuple[Element, ...]
    removed: tuple[Element, ...]
    changed: tuple[Element, ...]
    old: Mapping[Element, Content]
    new: Mapping[Element, Content]

    @property
    def empty(self) -> bool:
        return not (self.added or self.removed or self.changed)


def diff(old: Program, new: Program) -> ProgramDiff:
    """The elements added, removed and changed from `old` to `new`.

    The trees are compared machine by machine: subtrees that an incremental re-parse
    reused (the same objects), or that compare equal, are passed over without listing
    their elements, so an edit costs little more than the parts it touched.
    """
    found = _Found()
    _diff_scope(found, "var", "", old.variables, new.variables, lambda v: v.init.text)
    old_spawns: dict[str, str] = {}
    for spawn in old.spawns:
        old_spawns.setdefault(spawn.machine, spawn.state)
    new_spawns: dict[str, str] = {}
    for spawn in new.spawns:
        new_spawns.setdefault(spawn.machine, spawn.state)
    found.compare("spawn", "", old_spawns, new_spawns)
    _diff_machines(found, "", old.machines, new.machines)
    order = Element.sort_key
    return ProgramDiff(
        tuple(sorted(found.added, key=order)), tuple(sorted(found.removed, key=order)),
        tuple(sorted(found.changed, key=order)), Contents(old), Contents(new),
    )


class _Found:
    def __init__(self) -> None:
        self.added: list[Element] = []
        self.removed: list[Element] = []
        self.changed: list[Element] = []

    def compare(self, kind: str, machine: str, before: dict[str, Any], after: dict[str, Any]
                ) -> None:
        """Elements of one kind in one scope, by name: `before` and `after` hold contents."""
        for name, content in after.items():
            if name not in before:
                self.added.append(Element(kind, machine, name))
            elif before[name] != content:
                self.changed.append(Element(kind, machine, name))
        self.removed.extend(Element(kind, machine, name) for name in before if name not in after)


def _diff_scope(found: _Found, kind: str, machine: str, before: tuple[Any, ...],
                after: tuple[Any, ...], content: Callable[[Any], Content]) -> None:
    if same_nodes(before, after) or before == after:
        return  # equal blocks have equal sources, hence equal texts
    found.compare(kind, machine, {i.name: content(i) for i in before},
                  {i.name: content(i) for i in after})


def _diff_machines(found: _Found, parent: str, before: tuple[Machine, ...],
                   after: tuple[Machine, ...]) -> None:
    if before is after:
        return
    old = {machine.name: machine for machine in before}
    new = {machine.name: machine for machine in after}
    for name, machine in new.items():
        if name in old:
            _diff_machine(found, old[name], machine)
        else:
            found.added.extend(_subtree(machine, parent))
    for name, machine in old.items():
        if name not in new:
            found.removed.extend(_subtree(machine, parent))


def _subtree(machine: Machine, parent: str) -> list[Element]:
    listed: dict[Element, Content] = {}
    _machine_elements(machine, parent, listed)
    return list(listed)


def _diff_machine(found: _Found, old: Machine, new: Machine) -> None:
    if same_node(old, new):
        return
    path = new.path
    _diff_scope(found, "var", path, old.variables, new.variables, lambda v: v.init.text)
    _diff_scope(found, "event", path, old.events, new.events, lambda e: e.block.text)
    if not same_nodes(old.transitions, new.transitions) and old.transitions != new.transitions:
        before: dict[Element, Content] = {}
        after: dict[Element, Content] = {}
        _transition_elements(old, before)
        _transition_elements(new, after)
        found.added.extend(e for e in after if e not in before)
        found.removed.extend(e for e in before if e not in after)
    old_states = {state.name: state for state in old.states}
    for state in new.states:
        previous = old_states.pop(state.name, None)
        if previous is None:
            found.added.append(Element("state", path, state.name))
            for nested in state.machines:
                found.added.extend(_subtree(nested, f"{path}/{state.name}"))
        elif not same_node(previous, state) and previous != state:
            if state_content(previous) != state_content(state):
                found.changed.append(Element("state", path, state.name))
            _diff_machines(found, f"{path}/{state.name}", previous.machines, state.machines)
    for name, state in old_states.items():
        found.removed.append(Element("state", path, name))
        for nested in state.machines:
            found.removed.extend(_subtree(nested, f"{path}/{name}"))


def diff_elements(before: Mapping[Element, Content], after: Mapping[Element, Content]
                  ) -> ProgramDiff:
    """`diff` for element sets already computed."""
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
