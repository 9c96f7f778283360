"""Moving breakpoints across a live update's renames (issue 7): where each breakpoint of
the old program points in the new one.

Pure: `follow_renames(breakpoints, old, new, renamed)` reads two program versions and the
update's `renamed` triples ``(kind, old path, new path)`` and returns the breakpoints that
moved, as (old, new) pairs. A state breakpoint follows its machines and states (an instance
path segment by segment, a ``machine/state`` form when every machine of that name agrees);
a ``source->target`` breakpoint follows its states; a transition named in a breakpoint
follows a transition renamed by the same edit (one transition gone from a machine, one
added to it, the same but for the name). Anything ambiguous does not move: the interpreter
then keeps the breakpoint if its target still exists, and drops it with a notification if
not (`Breakpoints.revalidate`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from ..language.syntax import Machine, Transition
from .breakpoints import STATE, TRANSITION, Breakpoint, problem
from .version import ProgramVersion

Renamed = Sequence[tuple[str, str, str]]


class _Paths:
    """The old-to-new mapping of machine and state paths, and of event and variable names,
    that one update's renames imply."""

    def __init__(self, renamed: Renamed) -> None:
        pairs = [(old, new) for kind, old, new in renamed if kind in ("machine", "state")]
        self.prefixes = sorted(pairs, key=lambda pair: -len(pair[0]))
        self.names: dict[str, set[str]] = {}
        for kind, old, new in renamed:
            if kind in ("event", "var"):
                self.names.setdefault(old.rpartition(":")[2], set()).add(
                    new.rpartition(":")[2])

    def path(self, old: str) -> str:
        """The new path of a machine or state path of the old program (the renamed
        containers' keys are whole old paths, so the longest matching prefix says it all)."""
        for before, after in self.prefixes:
            if old == before or old.startswith(before + "/"):
                return after + old[len(before):]
        return old

    def last(self, old: str) -> str:
        return self.path(old).rpartition("/")[2]

    def state(self, machine: str, state: str | None) -> str | None:
        """The new name of state `state` of the old machine at path `machine`."""
        return None if state is None else self.last(f"{machine}/{state}")

    def same_name(self, old: object, new: object) -> bool:
        return old == new or isinstance(old, str) and new in self.names.get(old, ())


def follow_renames(breakpoints: Iterable[Breakpoint], old: ProgramVersion,
                   new: ProgramVersion, renamed: Renamed) -> list[tuple[Breakpoint, Breakpoint]]:
    """The breakpoints an update moved: (old breakpoint, new breakpoint) pairs."""
    paths = _Paths(renamed)
    moves: list[tuple[Breakpoint, Breakpoint]] = []
    for breakpoint in breakpoints:
        target: str | None = None
        if breakpoint.kind == STATE:
            target = _state(breakpoint.target, old, paths)
        elif breakpoint.kind == TRANSITION and "->" in breakpoint.target:
            target = _arrow(breakpoint.target, old, paths)
        elif breakpoint.kind == TRANSITION and problem(new.program, breakpoint) is not None:
            target = _renamed_transition(breakpoint.target, old, new, paths)
        if target is None or target == breakpoint.target:
            continue
        moved = Breakpoint(breakpoint.kind, target)
        if problem(new.program, moved) is None:
            moves.append((breakpoint, moved))
    return moves


def _state(target: str, old: ProgramVersion, paths: _Paths) -> str | None:
    parts = target.split("/")
    if len(parts) % 2 or not all(parts):
        return None
    if len(parts) == 2:  # machine/state: every machine of that name must agree
        found = {
            f"{paths.last(m.path)}/{paths.state(m.path, parts[1])}"
            for m in old.index.machines.values()
            if m.name == parts[0] and m.state(parts[1]) is not None
        }
        return found.pop() if len(found) == 1 else None
    return _instance_path(parts, old, paths)


def _instance_path(parts: list[str], old: ProgramVersion, paths: _Paths) -> str | None:
    """An instance path, resolved machine by machine as spawns resolve them (a machine
    spawned away from where it is defined has an instance path unlike its own path)."""
    machine: Machine | None = old.index.top_machines.get(parts[0])
    shown: list[str] = []
    for position in range(0, len(parts), 2):
        if machine is None:
            return None
        state = machine.state(parts[position + 1])
        if state is None:
            return None
        shown += [paths.last(machine.path), paths.last(f"{machine.path}/{state.name}")]
        if position + 2 < len(parts):
            machine = old.index.resolve_spawn(machine.path, state, parts[position + 2])
    return "/".join(shown)


def _arrow(target: str, old: ProgramVersion, paths: _Paths) -> str | None:
    source, _, goal = target.partition("->")
    found = set()
    for machine in old.index.machines.values():
        for transition in machine.transitions:
            if transition.target != goal or transition.source not in (source, None):
                continue
            states = {s.name for s in machine.states}
            new_source = paths.state(machine.path, source) if source in states else source
            found.add(f"{new_source}->{paths.state(machine.path, goal)}")
    return found.pop() if len(found) == 1 else None


def _renamed_transition(name: str, old: ProgramVersion, new: ProgramVersion,
                        paths: _Paths) -> str | None:
    """The new name of transition `name` when the same edit renamed it (and only it)."""
    found = set()
    for machine in old.index.machines.values():
        named = [t for t in machine.transitions if t.name == name]
        if not named:
            continue
        after = new.index.machines.get(paths.path(machine.path))
        if after is None or len(named) != 1:
            return None
        old_names = {t.name for t in machine.transitions}
        came = [t for t in after.transitions if t.name is not None and t.name not in old_names]
        matches = [t for t in came if _same_but_name(named[0], machine.path, t, paths)]
        if len(matches) != 1:
            return None
        found.add(matches[0].name)
    return found.pop() if len(found) == 1 else None


def _same_but_name(before: Transition, machine: str, after: Transition,
                   paths: _Paths) -> bool:
    if (before.kind, paths.state(machine, before.source), paths.state(machine, before.target)) \
            != (after.kind, after.source, after.target):
        return False
    return paths.same_name(before.trigger, after.trigger)
