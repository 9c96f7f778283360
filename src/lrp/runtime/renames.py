"""Recognising renames in a program diff: the first rule of the update planner.

A state (or machine) is renamed when, in one container, exactly one is removed and exactly
one is added and both have the same content (`body_text`: everything but the name). A
variable or event is renamed when exactly one is removed and one added in the same scope
with the same initialiser or condition. Containers are matched outer before inner, so
everything inside a renamed machine or state is mapped to its new path and is neither
removed nor added. `Renames` maps old paths to new ones; it is pure data.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

from ..language.diff import Element, ProgramDiff, body_text
from ..language.syntax import Block, Machine, Spawn, State
from .version import ProgramVersion


@dataclass(frozen=True, slots=True)
class Rename:
    """One element renamed: its kind and its old and new element."""

    kind: str
    old: Element
    new: Element

    def triple(self) -> tuple[str, str, str]:
        return (self.kind, self.old.key, self.new.key)


@dataclass(slots=True)
class Renames:
    """The renames of one update, and the old-to-new mapping of paths they imply."""

    found: list[Rename] = field(default_factory=list)
    prefixes: list[tuple[str, str]] = field(default_factory=list)  # longest first

    def path(self, old: str) -> str:
        """The new path of a machine or state path of the old program."""
        for before, after in self.prefixes:
            if old == before or old.startswith(before + "/"):
                return after + old[len(before):]
        return old

    def element(self, old: Element) -> Element:
        """Where an element of the old program sits in the new one, by the renames."""
        new = Element(old.kind, self.path(old.machine), old.name)
        for rename in self.found:
            if rename.old == new:
                return rename.new
        return new

    def add(self, rename: Rename) -> None:
        self.found.append(rename)
        if rename.kind in ("machine", "state"):
            self.prefixes.append((rename.old.key, rename.new.key))
            self.prefixes.sort(key=lambda pair: -len(pair[0]))


def _depth(element: Element) -> int:
    return element.key.count("/")


def _node(version: ProgramVersion, element: Element) -> State | Machine | None:
    index = version.index
    if element.kind == "machine":
        return index.machines.get(element.key)
    return index.states.get(element.machine, {}).get(element.name)


def _same_body(old: State | Machine, new: State | Machine) -> bool:
    """Equal but for the node's own name (and the paths it implies), by comparing the
    trees; False may still be a rename whose blocks differ only in layout (`body_text`)."""
    if isinstance(old, Machine) and isinstance(new, Machine):
        return (old.variables == new.variables and old.events == new.events
                and old.transitions == new.transitions and len(old.states) == len(new.states)
                and all(a.name == b.name and _same_body(a, b)
                        for a, b in zip(old.states, new.states, strict=True)))
    if isinstance(old, State) and isinstance(new, State):
        return (old.onentry == new.onentry and old.running == new.running
                and old.onexit == new.onexit and len(old.machines) == len(new.machines)
                and all(a.name == b.name and _same_body(a, b)
                        for a, b in zip(old.machines, new.machines, strict=True)))
    return False


def find_renames(changes: ProgramDiff, old: ProgramVersion, new: ProgramVersion) -> Renames:
    """Every rename in `changes` (old to new), containers outer before inner."""
    renames = Renames()
    containers = ("machine", "state")
    removed = [e for e in changes.removed if e.kind in containers]
    added = [e for e in changes.added if e.kind in containers]
    for depth in sorted({_depth(e) for e in removed} & {_depth(e) for e in added}):
        gone: dict[tuple[str, str], list[Element]] = defaultdict(list)
        carried: set[Element] = set()
        for element in removed:
            if _depth(element) != depth:
                continue
            moved = Element(element.kind, renames.path(element.machine), element.name)
            if moved in changes.new:
                carried.add(moved)  # inside a renamed container: not removed at all
            else:
                gone[(element.kind, moved.machine)].append(element)
        came: dict[tuple[str, str], list[Element]] = defaultdict(list)
        for element in added:
            if _depth(element) == depth and element not in carried:
                came[(element.kind, element.machine)].append(element)
        for group, before in gone.items():
            after = came.get(group, [])
            if len(before) == 1 and len(after) == 1:
                old_node, new_node = _node(old, before[0]), _node(new, after[0])
                if old_node is not None and new_node is not None and (
                    _same_body(old_node, new_node) or body_text(old_node) == body_text(new_node)
                ):
                    renames.add(Rename(group[0], before[0], after[0]))
    _match_scoped(changes, renames, "var")
    _match_scoped(changes, renames, "event")
    return renames


def _match_scoped(changes: ProgramDiff, renames: Renames, kind: str) -> None:
    """Variables and events: one removed, one added in the same scope, same content."""
    gone: dict[str, list[Element]] = defaultdict(list)
    for element in changes.removed:
        if element.kind == kind:
            moved = Element(kind, renames.path(element.machine), element.name)
            if moved not in changes.new:
                gone[moved.machine].append(element)
    came: dict[str, list[Element]] = defaultdict(list)
    for element in changes.added:
        if element.kind == kind:
            came[element.machine].append(element)
    for scope, before in gone.items():
        after = came.get(scope, [])
        if len(before) == 1 and len(after) == 1:
            if changes.old[before[0]] == changes.new[after[0]]:
                renames.add(Rename(kind, before[0], after[0]))


def same_onentry(renames: Renames, old: ProgramVersion, old_machine: str, old_state: State,
                 new: ProgramVersion, new_machine: str, new_state: State) -> bool:
    """Do two onentry lists agree, counting references renamed by the same edit as equal?"""
    if len(old_state.onentry) != len(new_state.onentry):
        return False
    for before, after in zip(old_state.onentry, new_state.onentry, strict=True):
        if isinstance(before, Block) or isinstance(after, Block):
            if not (isinstance(before, Block) and isinstance(after, Block)
                    and before.text == after.text):
                return False
            continue
        assert isinstance(before, Spawn) and isinstance(after, Spawn)
        if (before.machine, before.state) == (after.machine, after.state):
            continue
        target = old.index.resolve_spawn(old_machine, old_state, before.machine)
        if target is None:
            return False
        moved = renames.path(target.path)
        resolved = new.index.resolve_spawn(new_machine, new_state, after.machine)
        start = renames.path(f"{target.path}/{before.state}")
        if resolved is None or resolved.path != moved or start != f"{moved}/{after.state}":
            return False
    return True
