"""``lrp run --until``: which state paths the structure of a program can produce.

An instance path alternates machine and state names from a top-level spawn down:
``follower/looking/lookalgo/lookleft`` is state ``lookleft`` of the ``lookalgo`` spawned on
entry to state ``looking`` of the root ``follower``. `until_problem` walks a given path
through the program's spawns (resolved as the interpreter resolves them) and says where it
leaves what the program can ever run, with the closest path it can.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator

from ..language import Program
from ..language.suggest import did_you_mean, listing
from ..language.syntax import Machine, Spawn, State
from ..runtime.index import ProgramIndex

#: At most this many producible paths are considered for a suggestion (recursive spawns
#: make the set infinite; a huge program makes it large).
MAX_SUGGESTIONS = 5000


def shape_problem(path: str) -> str | None:
    """Why `path` is not a state path at all (no program can have it), or None."""
    parts = path.split("/")
    if len(parts) < 2 or len(parts) % 2 or not all(parts):
        return (f"'{path}' is not a state path: expected machine/state, e.g. follower/end, "
                "or machine/state/machine/state for a nested machine")
    return None


def until_problem(program: Program, path: str) -> str | None:
    """Why state path `path` can never become active in `program`, or None."""
    shape = shape_problem(path)
    if shape is not None:
        return shape
    parts = path.split("/")
    index = ProgramIndex(program)
    runnable = _roots(program, index)
    for level in range(0, len(parts), 2):
        machine_name, state_name = parts[level], parts[level + 1]
        machine = runnable.get(machine_name)
        if machine is None:
            where = ("at top level" if level == 0
                     else f"in state '{'/'.join(parts[:level])}'")
            problem = f"no machine '{machine_name}' runs {where}"
            return problem + _suggestion(program, index, path, parts, runnable)
        state = machine.state(state_name)
        if state is None:
            names = [s.name for s in machine.states]
            hint = did_you_mean(state_name, names) or f"; its states: {listing(names)}"
            return f"machine '{machine_name}' has no state '{state_name}'{hint}"
        runnable = _spawned_in(index, machine, state)
    return None


def _roots(program: Program, index: ProgramIndex) -> dict[str, Machine]:
    roots: dict[str, Machine] = {}
    for spawn in program.spawns:
        machine = index.top_machines.get(spawn.machine)
        if machine is not None:
            roots.setdefault(machine.name, machine)
    return roots


def _spawned_in(index: ProgramIndex, machine: Machine, state: State) -> dict[str, Machine]:
    """The machines an onentry spawn of `state` (of `machine`) starts, by name."""
    found: dict[str, Machine] = {}
    for item in state.onentry:
        if isinstance(item, Spawn):
            spawned = index.resolve_spawn(machine.path, state, item.machine)
            if spawned is not None:
                found.setdefault(spawned.name, spawned)
    return found


def producible(program: Program, index: ProgramIndex, depth: int) -> Iterator[str]:
    """State paths the program can produce, breadth first, at most `depth` machines deep."""
    level: list[tuple[str, dict[str, Machine]]] = [("", _roots(program, index))]
    for _ in range(depth):
        deeper: list[tuple[str, dict[str, Machine]]] = []
        for prefix, machines in level:
            for machine in machines.values():
                for state in machine.states:
                    state_path = f"{prefix}{machine.name}/{state.name}"
                    yield state_path
                    deeper.append((f"{state_path}/", _spawned_in(index, machine, state)))
        level = deeper


def _suggestion(program: Program, index: ProgramIndex, path: str, parts: list[str],
                runnable: dict[str, Machine]) -> str:
    """`` (did you mean 'a/b/c/d'?)``: a producible path ending in the same machine and state
    if there is one, else the closest producible path; or the machines that can run there."""
    candidates: list[str] = []
    for number, candidate in enumerate(producible(program, index, len(parts) // 2 + 1)):
        if number >= MAX_SUGGESTIONS:
            break
        candidates.append(candidate)
    tail = "/" + "/".join(parts[-2:])
    same_end = [c for c in candidates if c.endswith(tail) or c == tail[1:]]
    candidates = [c for c in candidates if c.count("/") == len(parts) - 1]  # as deep
    if same_end:
        best = difflib.get_close_matches(path, same_end, n=1, cutoff=0.0)
        return f" (did you mean '{best[0]}'?)"
    best = difflib.get_close_matches(path, candidates, n=1, cutoff=0.6)
    if best:
        return f" (did you mean '{best[0]}'?)"
    if runnable:
        return f"; machines that run there: {', '.join(sorted(runnable))}"
    return ""
