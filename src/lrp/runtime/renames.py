"""Recognising renames in a program diff: the first rule of the update planner.

A state (or machine) is renamed when, in one container, exactly one is removed and exactly
one is added and both have the same content (`same_content`: everything but the name). The
diff applies that rule as it walks the trees, outer before inner, so what a renamed machine
or state holds is compared with its old self under the new path and is neither removed nor
added, nor even listed. A variable or event is renamed when exactly one is removed and one
added in the same scope with the same initialiser or condition. `Renames` maps old paths to
new ones; it is pure data.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

from ..language.diff import Element, ProgramDiff, body_text
from ..language.positions import same_node, same_nodes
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


def _same_body(old: State | Machine, new: State | Machine) -> bool:
    """Equal but for the node's own name (and the paths it implies), by comparing the
    trees; False may still be a rename whose blocks differ only in layout (`body_text`)."""
    if isinstance(old, Machine) and isinstance(new, Machine):
        return (old.variables == new.variables and old.events == new.events
                and (same_nodes(old.transitions, new.transitions)
                     or old.transitions == new.transitions)
                and len(old.states) == len(new.states)
                and all(same_node(a, b) or (a.name == b.name and _same_body(a, b))
                        for a, b in zip(old.states, new.states, strict=True)))
    if isinstance(old, State) and isinstance(new, State):
        return (old.onentry == new.onentry and old.running == new.running
                and old.onexit == new.onexit and len(old.machines) == len(new.machines)
                and all(a.name == b.name and _same_body(a, b)
                        for a, b in zip(old.machines, new.machines, strict=True)))
    return False


def same_content(old: State | Machine, new: State | Machine) -> bool:
    """The rename rule for containers: one state (or machine) removed and one added in a
    scope are a rename when everything but their names is the same, layout aside."""
    return type(old) is type(new) and (_same_body(old, new) or body_text(old) == body_text(new))


def find_renames(changes: ProgramDiff) -> Renames:
    """Every rename in `changes` (old to new), containers outer before inner: the machines
    and states the diff paired by `same_content`, then variables and events."""
    renames = Renames()
    for before, after in changes.renamed:
        renames.add(Rename(before.kind, before, after))
    _match_scoped(changes, renames, "var")
    _match_scoped(changes, renames, "event")
    return renames


def _match_scoped(changes: ProgramDiff, renames: Renames, kind: str) -> None:
    """Variables and events: one removed, one added in the same scope, same content."""
    gone: dict[str, list[Element]] = defaultdict(list)
    for element in changes.of_kind("removed", kind):
        moved = Element(kind, renames.path(element.machine), element.name)
        if moved not in changes.new:
            gone[moved.machine].append(element)
    came: dict[str, list[Element]] = defaultdict(list)
    for element in changes.of_kind("added", kind):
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
