"""Lookup tables computed once per program version: what the interpreter asks every step.

Everything is keyed by lexical machine paths, so two parses of one text index alike.
"""

from __future__ import annotations

from ..language.syntax import Event, Machine, Program, State, Transition


class ProgramIndex:
    """Machines by path, the candidate transitions of each state in lexical order, and the
    lexical resolution of event and spawn names."""

    def __init__(self, program: Program) -> None:
        self.program = program
        self.machines: dict[str, Machine] = {}
        self.states: dict[str, dict[str, State]] = {}
        self.parent_state: dict[str, tuple[str, State] | None] = {}
        self.top_machines = {machine.name: machine for machine in program.machines}
        self.candidates: dict[tuple[str, str], tuple[Transition, ...]] = {}
        self._events: dict[tuple[str, str], tuple[str, Event] | None] = {}
        for machine in program.machines:
            self._add(machine, None)

    def _add(self, machine: Machine, parent: tuple[str, State] | None) -> None:
        self.machines[machine.path] = machine
        self.parent_state[machine.path] = parent
        self.states[machine.path] = {state.name: state for state in machine.states}
        # Each state's candidates in lexical order: its own transitions and the wildcards.
        by_source: dict[str | None, list[tuple[int, Transition]]] = {}
        wildcards: list[tuple[int, Transition]] = []
        for position, transition in enumerate(machine.transitions):
            if transition.kind == "wildcard":
                wildcards.append((position, transition))
            else:
                by_source.setdefault(transition.source, []).append((position, transition))
        path, candidates = machine.path, self.candidates
        if not wildcards:  # the usual case: a state's own transitions, already in order
            plain = {source: tuple([t for _, t in pairs]) for source, pairs in by_source.items()}
        for state in machine.states:
            if wildcards:
                merged = sorted(by_source.get(state.name, []) + wildcards, key=lambda p: p[0])
                candidates[(path, state.name)] = tuple([t for _, t in merged])
            else:
                candidates[(path, state.name)] = plain.get(state.name, ())
            for nested in state.machines:
                self._add(nested, (path, state))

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
