"""Deciding what a live update does to the run, as a value: `plan_update` (rules U3, U4).

The planner is pure: from the old and new program versions and a read-only view of the live
instances it computes an `UpdatePlan` (renames, restarts, variables to drop, rename or
initialise, top-level roots to stop or start). The interpreter then applies the plan.

Two policies. ``paper`` is the paper's section 4.1: an active state removed or its onentry
changed, or the machine of a live instance removed, restarts the whole program. ``local``
(the default) first recognises renames, which keep running under their new names, and then
restarts only what an edit made undefined: it re-enters an active state whose onentry
changed, restarts the one instance whose active state was removed, and discards an instance
whose machine was removed.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

from ..language.diff import Element, ProgramDiff, diff
from ..language.syntax import Program, Spawn
from .renames import Renames, find_renames, same_content, same_onentry
from .version import ProgramVersion

Policy = Literal["local", "paper"]
POLICIES: tuple[str, ...] = ("local", "paper")
Action = Literal["program", "restarted", "reentered", "stopped"]


@dataclass(frozen=True, slots=True)
class LiveInstance:
    """What the planner sees of a live instance: its path, machine path, active state and
    the path of the instance owning it (None for a root)."""

    path: str
    machine: str
    state: str
    owner: str | None = None


@dataclass(frozen=True, slots=True)
class Move:
    """A live instance carried onto the new program: its old path, its machine's new path,
    the new name of its active state (None when that state is gone)."""

    path: str
    machine: str
    state: str | None


@dataclass(frozen=True, slots=True)
class Restart:
    """One local restart (or, with action ``program``, the whole program's).

    `path` is the instance's old path and `new_path` its path in the new program; `start`
    is the spawn whose start state a ``restarted`` instance enters.
    """

    path: str
    new_path: str
    action: Action
    reason: str
    start: Spawn | None = None

    def entry(self) -> tuple[str, str, str]:
        return (self.new_path, self.action, self.reason)


@dataclass(frozen=True, slots=True)
class UpdatePlan:
    """Everything an update will do, computed before anything is done."""

    policy: str
    changes: ProgramDiff
    renamed: tuple[tuple[str, str, str], ...] = ()
    restarts: tuple[Restart, ...] = ()
    moves: tuple[Move, ...] = ()
    drop_variables: tuple[Element, ...] = ()  # in the new program's paths
    rename_variables: tuple[tuple[Element, str], ...] = ()  # new element, old name
    init_variables: frozenset[Element] = field(default_factory=frozenset)
    stop_roots: tuple[str, ...] = ()  # machine paths whose top-level spawn was removed
    start_roots: bool = True  # try every top-level spawn without a root instance

    @property
    def restarts_program(self) -> bool:
        return any(restart.action == "program" for restart in self.restarts)


def plan_update(old: ProgramVersion | Program, new: ProgramVersion | Program,
                live: Iterable[LiveInstance], policy: str = "local") -> UpdatePlan:
    """What updating from `old` to `new` does to the `live` instances (parents first)."""
    if policy not in POLICIES:
        raise ValueError(f"update_policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    old = old if isinstance(old, ProgramVersion) else ProgramVersion.of(old)
    new = new if isinstance(new, ProgramVersion) else ProgramVersion.of(new)
    changes = diff(old.program, new.program, same_content if policy == "local" else None)
    live = tuple(live)
    if changes.empty:
        moves = tuple(Move(i.path, i.machine, i.state) for i in live)
        return UpdatePlan(policy, changes, moves=moves, start_roots=False)
    if policy == "paper":
        reason = _paper_reason(changes, live)
        if reason is not None:
            return UpdatePlan(policy, changes, restarts=(Restart("", "", "program", reason),))
        renames = Renames()
        restarts: tuple[Restart, ...] = ()
    else:
        renames = find_renames(changes)
        restarts = _local_restarts(renames, old, new, live)
    return _continue(policy, changes, renames, restarts, new, live)


def _paper_reason(changes: ProgramDiff, live: tuple[LiveInstance, ...]) -> str | None:
    """U3 as the paper has it: why the whole program restarts, naming the element."""
    _, removed, changed = changes.listings  # looked up without making every element
    for instance in live:
        parent, _, name = instance.machine.rpartition("/")
        if Element("machine", parent, name) in removed:
            return f"machine '{instance.machine}' of live instance '{instance.path}' was removed"
        state = Element("state", instance.machine, instance.state)
        if state in removed:
            return f"active state '{instance.path}/{instance.state}' was removed"
        if state in changed:
            before, after = changes.old[state], changes.new[state]
            if before.onentry != after.onentry:  # type: ignore[union-attr]
                return f"the onentry of active state '{instance.path}/{instance.state}' changed"
    return None


def _local_restarts(renames: Renames, old: ProgramVersion, new: ProgramVersion,
                    live: tuple[LiveInstance, ...]) -> tuple[Restart, ...]:
    """Local restarts, outermost first; nothing is planned below an instance that has one."""
    restarts: list[Restart] = []
    placed: dict[str, tuple[str, str, str]] = {}  # old path: new path, machine, state
    # Instance paths stay unique (R5, R6): the instances that keep their machine's name hold
    # their place under their owner; one whose machine was renamed onto a name another
    # instance there holds (an outer machine of that name that its owner state spawned) is
    # stopped instead of taking the same path.
    held = {(i.owner, _name(i.machine)) for i in live
            if renames.path(i.machine) in new.index.machines
            and _name(renames.path(i.machine)) == _name(i.machine)}
    for instance in live:
        owner = placed.get(instance.owner) if instance.owner is not None else None
        if instance.owner is not None and owner is None:
            continue  # below an instance that restarts: it goes with it
        machine = renames.path(instance.machine)
        name = _name(machine)
        path = f"{owner[0]}/{owner[2]}/{name}" if owner is not None else name
        old_state = f"{instance.path}/{instance.state}"
        if machine not in new.index.machines:
            restarts.append(Restart(instance.path, path, "stopped",
                                    f"machine '{instance.machine}' of live instance "
                                    f"'{instance.path}' was removed"))
            continue
        if name != _name(instance.machine):
            if (instance.owner, name) in held:
                kept = _name(instance.machine)
                here = f"{owner[0]}/{owner[2]}/{kept}" if owner is not None else kept
                restarts.append(Restart(instance.path, here, "stopped",
                                        f"machine '{instance.machine}' was renamed to "
                                        f"'{machine}', but another live instance has the "
                                        f"path '{path}'"))
                continue
            held.add((instance.owner, name))
        state = renames.path(f"{instance.machine}/{instance.state}").rsplit("/", 1)[-1]
        states = new.index.states[machine]
        if state not in states:
            spawn = _creating_spawn(new, machine, owner)
            reason = f"active state '{old_state}' was removed"
            if spawn is not None and spawn.state in states:
                restarts.append(Restart(instance.path, path, "restarted", reason, spawn))
            else:
                why = "no spawn in the program starts it" if spawn is None else (
                    f"its spawn names the unknown start state '{spawn.state}'")
                restarts.append(Restart(instance.path, path, "stopped", f"{reason}, and {why}"))
            continue
        before = old.index.states[instance.machine][instance.state]
        after = states[state]
        if before.onentry != after.onentry and not same_onentry(
            renames, old, instance.machine, before, new, machine, after
        ):
            restarts.append(Restart(instance.path, path, "reentered",
                                    f"the onentry of active state '{path}/{state}' changed"))
            continue
        placed[instance.path] = (path, machine, state)
    return tuple(restarts)


def _name(machine_path: str) -> str:
    return machine_path.rsplit("/", 1)[-1]


def _creating_spawn(new: ProgramVersion, machine: str,
                    owner: tuple[str, str, str] | None) -> Spawn | None:
    """The spawn that starts `machine`: the top-level one for a root, else the first in the
    onentry of the owner's active state that names it."""
    if owner is None:
        name = machine.rsplit("/", 1)[-1]
        return next((s for s in new.program.spawns if s.machine == name), None)
    _, owner_machine, owner_state_name = owner
    owner_state = new.index.states[owner_machine][owner_state_name]
    for item in owner_state.onentry:
        if isinstance(item, Spawn):
            resolved = new.index.resolve_spawn(owner_machine, owner_state, item.machine)
            if resolved is not None and resolved.path == machine:
                return item
    return None


def _continue(policy: str, changes: ProgramDiff, renames: Renames,
              restarts: tuple[Restart, ...], new: ProgramVersion,
              live: tuple[LiveInstance, ...]) -> UpdatePlan:
    """U4: carry every instance over (by the renames), and plan the variables and roots."""
    moves = []
    for instance in live:
        machine = renames.path(instance.machine)
        state = renames.path(f"{instance.machine}/{instance.state}").rsplit("/", 1)[-1]
        known = state in new.index.states.get(machine, {})
        moves.append(Move(instance.path, machine, state if known else None))
    renamed_vars = {r.new: r.old.name for r in renames.found if r.kind == "var"}
    renamed_away = {r.old for r in renames.found if r.kind == "var"}
    drop: list[Element] = []
    init: set[Element] = set(changes.of_kind("changed", "var"))
    carried: set[Element] = set()
    for element in changes.of_kind("removed", "var"):
        if element in renamed_away:
            continue
        moved = renames.element(element)
        if moved in changes.new and moved not in renamed_vars:
            carried.add(moved)  # inside a renamed machine
            if changes.new[moved] != changes.old[element]:
                init.add(moved)
        else:
            drop.append(moved)
    for element in changes.of_kind("added", "var"):
        if element not in carried and element not in renamed_vars:
            init.add(element)
    spawn_renames = {r.old.name: r.new.name for r in renames.found
                     if r.kind == "machine" and not r.old.machine}
    stop: list[str] = []
    for element in changes.of_kind("removed", "spawn"):
        renamed_to = spawn_renames.get(element.name)
        if renamed_to is None or Element("spawn", "", renamed_to) not in changes.new:
            stop.append(renames.path(element.name))
    return UpdatePlan(
        policy, changes,
        renamed=tuple(rename.triple() for rename in renames.found),
        restarts=restarts, moves=tuple(moves), drop_variables=tuple(drop),
        rename_variables=tuple(renamed_vars.items()), init_variables=frozenset(init),
        stop_roots=tuple(stop),
    )
