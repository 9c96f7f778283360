"""Static checks: problems the interpreter would only tolerate at run time, found before it runs.

`check(program)` is a pure function of a parsed `Program`. Names that resolve to nothing (a
transition's states and event, an ``ontime`` variable, a spawn's machine and start state) are
errors; unreachable states, machines never spawned, unused events and ignored duplicate spawns
are warnings, as are Python's own compile warnings in blocks. Names resolve lexically,
exactly as the interpreter resolves them. For the warnings, a misspelt name is taken to mean
its "did you mean" suggestion, so that one typo gives one diagnostic rather than an error
plus an unreachable state or an unused event.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from .blocks import block_warnings, has_warnings, program_blocks, state_blocks, warned
from .errors import Codes, Diagnostic, Span
from .suggest import MAX_LISTED, Names, closest, did_you_mean, listing
from .syntax import Block, Event, Machine, Program, Spawn, State, Transition

__all__ = ["MAX_LISTED", "check", "closest", "did_you_mean", "listing"]


def check(program: Program) -> list[Diagnostic]:
    """Every static problem of `program`, ordered by position in the text.

    It runs in time linear in the size of the program: names are indexed once, the
    reachability walk follows each transition once, and suggestions are looked for only for
    names that are missing (see `lrp.language.suggest`).
    """
    checker = _Checker(program)
    checker.run()
    return sorted(checker.diagnostics,
                  key=lambda d: (d.filename != program.filename, d.filename, d.line, d.column,
                                 d.message))


@dataclass(frozen=True, slots=True)
class _Place:
    """Where a machine sits: its enclosing machine and the state holding it (None at top)."""

    machine: Machine
    state: State


@dataclass(slots=True)
class _SpawnSite:
    """A spawn statement, the state whose onentry holds it (None at top level), what its
    machine name resolves to, and what it most likely means (`intended`, `start`: the
    resolved names, or their suggestions when misspelt)."""

    spawn: Spawn
    owner: tuple[Machine, State] | None
    machine: Machine | None
    intended: Machine | None = None
    start: str | None = None


_NONE_NESTED: dict[str, Machine] = {}  # the machines nested in a state that has none


def _first_by_name(machines: tuple[Machine, ...] | list[Machine]) -> dict[str, Machine]:
    found: dict[str, Machine] = {}
    for machine in machines:
        found.setdefault(machine.name, machine)
    return found


@dataclass(slots=True)
class _Checker:
    """One pass over a program, collecting diagnostics (see `check`). Every index is built
    once, up front or on first use, so no step rescans the program."""

    program: Program
    diagnostics: list[Diagnostic] = field(default_factory=list)
    places: dict[str, _Place | None] = field(default_factory=dict)
    machines: list[Machine] = field(default_factory=list)
    states: dict[str, Names] = field(default_factory=dict)
    events: dict[str, dict[str, Event]] = field(default_factory=dict)
    variables: dict[str, frozenset[str]] = field(default_factory=dict)
    scoped_events: dict[str, Names] = field(default_factory=dict)
    scoped_variables: dict[str, Names] = field(default_factory=dict)
    nested: dict[tuple[str, str], dict[str, Machine]] = field(default_factory=dict)
    spawnable_names: dict[tuple[str, str] | None, Names] = field(default_factory=dict)
    top: dict[str, Machine] = field(default_factory=dict)
    by_name: dict[str, Machine] = field(default_factory=dict)
    event_owner: dict[str, Machine] = field(default_factory=dict)
    variable_owner: dict[str, Machine] = field(default_factory=dict)

    def run(self) -> None:
        self._index()
        used: set[tuple[str, str]] = set()
        for machine in self.machines:
            self._transitions(machine, used)
        sites = list(self._spawn_sites())
        for site in sites:
            self._spawn(site)
        self._duplicate_spawns(sites)
        self._reachability(sites)
        self._unused_events(used)
        self._python_warnings()

    def _python_warnings(self) -> None:
        """Python's own compile warnings in blocks (``invalid decimal literal``), where
        Python points."""
        for block in _warned_blocks(self.program):
            source = self.program.source_of(block.span)  # a module's block: its file's text
            if source is not None:
                for message, line, column in block_warnings(block, source):
                    self.report("warning", f"Python {message} in block",
                                Span(line, column, line, column + 1, block.span.file),
                                code=Codes.PYTHON_WARNING)

    def _index(self) -> None:
        for machine in self.program.machines:
            self._place(machine, None)
        self.machines = self.program.all_machines()
        self.top = _first_by_name(self.program.machines)
        self.by_name = _first_by_name(self.machines)
        for machine in self.machines:
            self.states[machine.path] = Names(state.name for state in machine.states)
            events: dict[str, Event] = {}
            for event in machine.events:
                events.setdefault(event.name, event)
                self.event_owner.setdefault(event.name, machine)
            self.events[machine.path] = events
            self.variables[machine.path] = frozenset(var.name for var in machine.variables)
            for var in machine.variables:
                self.variable_owner.setdefault(var.name, machine)
            for state in machine.states:
                if state.machines:  # the rest read as _NONE_NESTED
                    self.nested.setdefault(
                        (machine.path, state.name), _first_by_name(state.machines))

    # -- reporting -------------------------------------------------------------------------

    def report(self, severity: str, message: str, span: Span, hint: str | None = None,
               *, code: str) -> None:
        width = span.end_column - span.column if span.end_line == span.line else 1
        self.diagnostics.append(Diagnostic(
            severity, message, span.line, span.column, self.program.file_of(span),
            self.program.source_of(span), max(width, 1), hint, code, span,
        ))

    @staticmethod
    def name_span(node: Machine | State | Event) -> Span:
        """The span of a clause's name (the clause's start if it has none)."""
        if node.name_span is not None:
            return node.name_span
        return Span.point(node.span.line, node.span.column)

    def states_hint(self, machine: Machine, wanted: str) -> str:
        names = self.states[machine.path]
        if not names:
            return f"machine '{machine.name}' has no states"
        return (f"machine '{machine.name}' has states: "
                f"{names.listing()}{names.did_you_mean(wanted)}")

    # -- lexical scope ---------------------------------------------------------------------

    def _place(self, machine: Machine, place: _Place | None) -> None:
        self.places[machine.path] = place
        for state in machine.states:
            for nested in state.machines:
                self._place(nested, _Place(machine, state))

    def chain(self, machine: Machine) -> list[Machine]:
        """The machine and its lexically enclosing machines, innermost first."""
        found = [machine]
        place = self.places.get(machine.path)
        while place is not None:
            found.append(place.machine)
            place = self.places.get(place.machine.path)
        return found

    def resolve_event(self, machine: Machine, name: str) -> tuple[Machine, Event] | None:
        for candidate in self.chain(machine):
            event = self.events[candidate.path].get(name)
            if event is not None:
                return candidate, event
        return None

    def events_in_scope(self, machine: Machine) -> Names:
        found = self.scoped_events.get(machine.path)
        if found is None:
            found = Names(event.name for scope in self.chain(machine) for event in scope.events)
            self.scoped_events[machine.path] = found
        return found

    def variables_in_scope(self, machine: Machine) -> Names:
        found = self.scoped_variables.get(machine.path)
        if found is None:
            names = [var.name for scope in self.chain(machine) for var in scope.variables]
            found = Names(names + [var.name for var in self.program.variables])
            self.scoped_variables[machine.path] = found
        return found

    def _owners(self, owner: tuple[Machine, State] | None) -> Iterator[tuple[str, str]]:
        """The states around a spawn in `owner`'s onentry, innermost first."""
        while owner is not None:
            machine, state = owner
            yield machine.path, state.name
            place = self.places.get(machine.path)
            owner = (place.machine, place.state) if place is not None else None

    def spawnable(self, owner: tuple[Machine, State] | None, name: str) -> Machine | None:
        """The machine `name` means in a spawn in `owner`'s onentry: nested in the state,
        nested in an enclosing state, then a top-level machine (innermost wins)."""
        for key in self._owners(owner):
            found = self.nested.get(key, _NONE_NESTED).get(name)
            if found is not None:
                return found
        return self.top.get(name)

    def spawnable_in(self, owner: tuple[Machine, State] | None) -> Names:
        """The names of the machines a spawn in `owner`'s onentry can name, innermost first."""
        key = None if owner is None else (owner[0].path, owner[1].name)
        found = self.spawnable_names.get(key)
        if found is None:
            names = [name for place in self._owners(owner)
                     for name in self.nested.get(place, _NONE_NESTED)]
            found = Names(names + [machine.name for machine in self.program.machines])
            self.spawnable_names[key] = found
        return found

    # -- transitions -----------------------------------------------------------------------

    def _transitions(self, machine: Machine, used: set[tuple[str, str]]) -> None:
        """Every transition of `machine`: both ends must be declared states, and a named
        trigger an event (``on``, wildcards) or a variable (``ontime``) in scope. One loop,
        the usual case (declared ends, a trigger that names nothing) without a call."""
        declared = self.states[machine.path].declared
        for transition in machine.transitions:
            source, trigger = transition.source, transition.trigger
            if source is not None and source not in declared:
                assert transition.source_span is not None
                self._unknown_state(machine, transition, "source state", source,
                                    transition.source_span)
            if transition.target not in declared:
                self._unknown_state(machine, transition, "state", transition.target,
                                    transition.target_span)
            if isinstance(trigger, str):
                span = transition.trigger_span or transition.span
                if transition.kind == "ontime":
                    self._timeout(machine, trigger, transition, span)
                elif transition.kind in ("on", "wildcard"):
                    self._event(machine, trigger, transition, span, used)

    def _unknown_state(self, machine: Machine, transition: Transition, what: str, name: str,
                       span: Span) -> None:
        self.report("error", f"unknown {what} '{name}' in transition '{transition.label()}'",
                    span, self.states_hint(machine, name), code=Codes.MISSING_STATE)

    def _event(self, machine: Machine, name: str, transition: Transition, span: Span,
               used: set[tuple[str, str]]) -> None:
        """A named trigger: mark the event it resolves to (or most likely means) as used."""
        resolved = self.resolve_event(machine, name)
        if resolved is not None:
            used.add((resolved[0].path, name))
            return
        names = self.events_in_scope(machine)
        guess = names.closest(name)
        meant = self.resolve_event(machine, guess) if guess is not None else None
        if meant is not None:
            used.add((meant[0].path, meant[1].name))
        hint = (
            f"events in scope: {names.listing()}{names.did_you_mean(name)}" if names
            else f"no events are declared in machine '{machine.name}' or around it"
        )
        owner = self.event_owner.get(name)
        if owner is not None:
            hint = (f"event '{name}' is declared in machine '{owner.path}', out of scope "
                    "here: a machine sees its own events and those of the machines around it")
        self.report("error", f"unknown event '{name}' in transition '{transition.label()}'",
                    span, hint, code=Codes.MISSING_EVENT)

    def _timeout(self, machine: Machine, name: str, transition: Transition,
                 span: Span) -> None:
        """``ontime NAME``: NAME must be a variable in scope."""
        names = self.variables_in_scope(machine)
        if name in names:
            return
        hint = (
            f"variables in scope: {names.listing()}{names.did_you_mean(name)}" if names
            else "no variables are in scope; declare one with (var NAME := [ms])"
        )
        owner = self.variable_owner.get(name)
        if owner is not None:
            hint = (f"variable '{name}' is declared in machine '{owner.path}', out of scope "
                    "here: a machine sees its own variables, those of the machines around it "
                    "and the globals")
        self.report(
            "error", f"unknown variable '{name}' in the timeout of transition "
            f"'{transition.label()}'",
            span, hint, code=Codes.MISSING_VARIABLE,
        )

    # -- spawns ----------------------------------------------------------------------------

    def _spawn_sites(self) -> Iterator[_SpawnSite]:
        for spawn in self.program.spawns:
            yield self._site(spawn, None)
        for machine in self.machines:
            for state in machine.states:
                for item in state.onentry:
                    if isinstance(item, Spawn):
                        yield self._site(item, (machine, state))

    def _site(self, spawn: Spawn, owner: tuple[Machine, State] | None) -> _SpawnSite:
        found = self.spawnable(owner, spawn.machine)
        intended = found
        if intended is None:
            guess = self.spawnable_in(owner).closest(spawn.machine)
            intended = self.spawnable(owner, guess) if guess is not None else None
        start = None
        if intended is not None:
            start = self.states[intended.path].closest(spawn.state)
        return _SpawnSite(spawn, owner, found, intended, start)

    def _spawn(self, site: _SpawnSite) -> None:
        spawn, machine = site.spawn, site.machine
        if machine is None:
            names = self.spawnable_in(site.owner)
            hint = f"machines in scope: {names.listing()}" if names else "no machines are in scope"
            hint += names.did_you_mean(spawn.machine)
            elsewhere = self.by_name.get(spawn.machine)
            if elsewhere is not None:
                place = self.places.get(elsewhere.path)
                where = f"'{place.machine.path}/{place.state.name}'" if place else "top level"
                hint = (f"machine '{spawn.machine}' is declared in state {where} and can only "
                        "be spawned from there or from states nested in it")
            self.report("error", f"spawn of unknown machine '{spawn.machine}'",
                        spawn.machine_span, hint, code=Codes.MISSING_MACHINE)
        elif spawn.state not in self.states[machine.path]:
            self.report(
                "error", f"spawn of machine '{machine.name}' in unknown state '{spawn.state}'",
                spawn.state_span, self.states_hint(machine, spawn.state),
                code=Codes.MISSING_STATE,
            )

    def _duplicate_spawns(self, sites: list[_SpawnSite]) -> None:
        """The interpreter ignores a second spawn of one machine in the same place."""
        first: dict[tuple[object, str], Spawn] = {}
        for site in sites:
            if site.machine is None:
                continue
            where = None if site.owner is None else (site.owner[0].path, site.owner[1].name)
            key = (where, site.machine.path)
            earlier = first.setdefault(key, site.spawn)
            if earlier is site.spawn:
                continue
            place = "at top level" if site.owner is None else f"in state '{site.owner[1].name}'"
            self.report(
                "warning",
                f"machine '{site.machine.name}' is already spawned {place} (at "
                f"{earlier.span.line}:{earlier.span.column}); this spawn is ignored",
                site.spawn.span, code=Codes.DUPLICATE_SPAWN,
            )

    # -- reachability ----------------------------------------------------------------------

    def _reachability(self, sites: list[_SpawnSite]) -> None:
        reached = self._reached(sites)
        spawned = {site.intended.path for site in sites if site.intended is not None}
        for machine in self.machines:
            if not machine.states:
                continue
            names = reached.get(machine.path)
            if not names:  # (only declared states are ever reached)
                if machine.path not in spawned:
                    self.report(
                        "warning", f"machine '{machine.name}' is never spawned",
                        self.name_span(machine), _spawn_hint(machine, self.places),
                        code=Codes.UNSPAWNED_MACHINE,
                    )
                continue  # spawned only from unreachable places: reported there
            for state in machine.states:
                if state.name not in names:
                    self.report(
                        "warning", f"unreachable state '{state.name}' in machine "
                        f"'{machine.name}'", self.name_span(state),
                        f"no spawn of '{machine.name}' starts in it and no transition from "
                        "a reachable state leads to it", code=Codes.UNREACHABLE_STATE,
                    )

    def _reached(self, sites: list[_SpawnSite]) -> dict[str, set[str]]:
        """The states reachable from the top-level spawns, by machine path: spawns start
        machines, transitions from reached states reach their targets, wildcards reach
        theirs from any reached state, and a reached state's onentry spawns run. Each
        transition is followed once: they are indexed by source state up front."""
        inner: dict[tuple[str, str], list[_SpawnSite]] = {}
        for site in sites:
            if site.owner is not None:
                inner.setdefault((site.owner[0].path, site.owner[1].name), []).append(site)
        edges, wildcards = self._edges()
        reached: dict[str, set[str]] = {}
        pending = [site for site in sites if site.owner is None]
        work: list[tuple[str, str]] = []
        while pending or work:
            for site in pending:
                if site.intended is not None and site.start is not None:
                    work.append((site.intended.path, site.start))
            pending = []
            while work:
                key = work.pop()
                path = key[0]
                names = reached.get(path)
                if names is None:  # the machine's first reached state: its wildcards too
                    names = reached[path] = set()
                    work.extend((path, target) for target in wildcards.get(path, ()))
                elif key[1] in names:
                    continue
                names.add(key[1])
                if key in inner:
                    pending.extend(inner[key])
                targets = edges.get(key)
                if targets is not None:
                    for target in targets:
                        work.append((path, target))
        return reached

    def _edges(self) -> tuple[dict[tuple[str, str], list[str]], dict[str, list[str]]]:
        """The targets each (machine path, state) leads to, and each machine's wildcard
        targets; misspelt ends read as their suggestion, ends with none are left out."""
        edges: dict[tuple[str, str], list[str]] = {}
        wildcards: dict[str, list[str]] = {}
        for machine in self.machines:
            path = machine.path
            names = self.states[path]
            declared = names.declared
            for transition in machine.transitions:
                target: str | None = transition.target
                if target not in declared:
                    target = names.closest(transition.target)
                    if target is None:
                        continue
                if transition.kind == "wildcard":
                    wildcards.setdefault(path, []).append(target)
                    continue
                source = transition.source
                if source is not None and source not in declared:
                    source = names.closest(source)
                if source is not None:
                    key = (path, source)
                    targets = edges.get(key)
                    if targets is None:
                        edges[key] = [target]
                    else:
                        targets.append(target)
        return edges, wildcards

    def _unused_events(self, used: set[tuple[str, str]]) -> None:
        for machine in self.machines:
            for event in machine.events:
                if (machine.path, event.name) not in used:
                    self.report(
                        "warning", f"unused event '{event.name}' in machine '{machine.name}'",
                        self.name_span(event),
                        "no transition of this machine or of a machine nested in it uses it",
                        code=Codes.UNUSED_EVENT,
                    )


def _warned_blocks(program: Program) -> list[Block]:
    """The blocks of `program` that Python gave compile warnings for. The bulk of them, the
    states', is looked at in the states as the parser built them (`origin`: the warnings
    are the same in a moved copy), so that a state a re-parse moved to another line is not
    moved in full just to find that its blocks have none; only a warned one is read moved."""
    found = [block for block in program_blocks(program, states=False) if warned(block)]
    for machine in program.all_machines():
        for state in machine.states:
            if has_warnings(state):
                found.extend(block for block in state_blocks(state) if block.code.warnings)
    return found


def _spawn_hint(machine: Machine, places: dict[str, _Place | None]) -> str:
    start = machine.states[0].name
    place = places.get(machine.path)
    if place is None:
        return f"start it with (spawn {machine.name} {start}) at top level or in an onentry"
    return (f"start it from state '{place.state.name}': "
            f"(onentry (spawn {machine.name} {start}))")
