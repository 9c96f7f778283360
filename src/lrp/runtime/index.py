"""Lookup tables computed once per program version: what the interpreter asks every step.

Everything is keyed by lexical machine paths, so two parses of one text index alike. A live
update indexes the new version from the old one: a machine the edit left as it was (the same
node) keeps its tables, and a machine's candidate table is built when first asked for, so an
edit inside one machine of 2,000 states costs about one pass over that machine's states.
"""

from __future__ import annotations

from ..language.syntax import Event, Machine, Program, State, Transition

Candidates = tuple[Transition, ...]


class CandidateTable:
    """The candidate transitions of each state, in lexical order: looked up as
    ``table.get((machine path, state name), ())``. A machine's table is built on first use;
    until a machine has been asked about a few states, each is answered by one scan of its
    transitions (a live update and the step after it ask about the active states only)."""

    __slots__ = ("_machines", "_states", "_tables", "_scanned")

    SCANS = 4  # states answered by a scan before a machine's whole table is built

    def __init__(self, machines: dict[str, Machine], states: dict[str, dict[str, State]],
                 tables: dict[str, dict[str, Candidates]]) -> None:
        self._machines = machines
        self._states = states
        self._tables = tables  # by machine path: state name -> candidates
        self._scanned: dict[str, dict[str, Candidates]] = {}  # by machine path, as `_tables`

    def get(self, key: tuple[str, str], default: Candidates = ()) -> Candidates:
        path, name = key
        table = self._tables.get(path)
        if table is None:
            machine = self._machines.get(path)
            if machine is None:
                return default
            if name not in self._states[path]:
                return default
            scanned = self._scanned.setdefault(path, {})
            found = scanned.get(name)
            if found is not None:
                return found
            if len(scanned) < self.SCANS:
                found = scanned[name] = _state_candidates(machine, name)
                return found
            table = self._tables[path] = _candidates(machine)
            self._scanned.pop(path, None)
        return table.get(name, default)

    def table(self, path: str) -> dict[str, Candidates] | None:
        """The table built for the machine at `path`, if any (for reuse by the next index)."""
        return self._tables.get(path)


def _state_candidates(machine: Machine, name: str) -> Candidates:
    """One state's candidates: its own transitions and the wildcards, in lexical order."""
    return tuple([transition for transition in machine.transitions
                  if transition.source == name or transition.kind == "wildcard"])


def _candidates(machine: Machine) -> dict[str, Candidates]:
    """State name -> its candidates: its own transitions and the wildcards, in lexical
    order (a transition from a state the machine lacks is nobody's candidate)."""
    transitions = machine.transitions
    if any(transition.kind == "wildcard" for transition in transitions):
        wildcards = [(position, transition) for position, transition in enumerate(transitions)
                     if transition.kind == "wildcard"]
        own: dict[str | None, list[tuple[int, Transition]]] = {}
        for position, transition in enumerate(transitions):
            if transition.kind != "wildcard":
                own.setdefault(transition.source, []).append((position, transition))
        return {state.name: tuple([t for _, t in sorted(own.get(state.name, []) + wildcards,
                                                         key=lambda pair: pair[0])])
                for state in machine.states}
    by_source: dict[str | None, list[Transition]] = {}
    for transition in transitions:  # the usual case: a state's own, already in order
        found = by_source.get(transition.source)
        if found is None:
            by_source[transition.source] = [transition]
        else:
            found.append(transition)
    return {source: tuple(found) for source, found in by_source.items()
            if source is not None}


class ProgramIndex:
    """Machines by path, the candidate transitions of each state in lexical order, and the
    lexical resolution of event and spawn names. With `previous` (the index of the version
    the program was edited from), the tables of machines left as they were are reused."""

    def __init__(self, program: Program, previous: ProgramIndex | None = None) -> None:
        self.program = program
        self.machines: dict[str, Machine] = {}
        self.states: dict[str, dict[str, State]] = {}
        self.parent_state: dict[str, tuple[str, State] | None] = {}
        self.top_machines = {machine.name: machine for machine in program.machines}
        tables: dict[str, dict[str, Candidates]] = {}
        self._events: dict[tuple[str, str], tuple[str, Event] | None] = {}
        for machine in program.machines:
            self._add(machine, None, previous, tables)
        self.candidates = CandidateTable(self.machines, self.states, tables)

    def _add(self, machine: Machine, parent: tuple[str, State] | None,
             previous: ProgramIndex | None, tables: dict[str, dict[str, Candidates]]) -> None:
        path = machine.path
        self.machines[path] = machine
        self.parent_state[path] = parent
        if previous is not None and previous.machines.get(path) is machine:
            self.states[path] = previous.states[path]  # unchanged: its nodes, its tables
            table = previous.candidates.table(path)
            if table is not None:
                tables[path] = table
        else:
            self.states[path] = {state.name: state for state in machine.states}
        for state in machine.states:
            if state.machines:
                for nested in state.machines:
                    self._add(nested, (path, state), previous, tables)

    def enclosing_machines(self, path: str) -> list[str]:
        """The machine at `path` and its lexically enclosing machines, innermost first."""
        chain = [path]
        parent = self.parent_state.get(path)
        while parent is not None:
            chain.append(parent[0])
            parent = self.parent_state.get(parent[0])
        return chain

    def resolve_event(self, machine_path: str, name: str) -> tuple[str, Event] | None:
        """The event `name` seen from a machine: its own, or an enclosing machine's."""
        key = (machine_path, name)
        if key not in self._events:
            found: tuple[str, Event] | None = None
            for path in self.enclosing_machines(machine_path):
                event = self.machines[path].event(name)
                if event is not None:
                    found = (path, event)
                    break
            self._events[key] = found
        return self._events[key]

    def resolve_spawn(
        self, machine_path: str | None, state: State | None, name: str
    ) -> Machine | None:
        """The machine a spawn names: nested in the state, in an enclosing state, or top-level."""
        while state is not None and machine_path is not None:
            for nested in state.machines:
                if nested.name == name:
                    return nested
            parent = self.parent_state.get(machine_path)
            machine_path, state = parent if parent is not None else (None, None)
        return self.top_machines.get(name)
