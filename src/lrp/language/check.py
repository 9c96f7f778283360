"""Static checks: problems the interpreter would only tolerate at run time, found before it runs.

`check(program)` is a pure function of a parsed `Program`. Names that resolve to nothing (a
transition's states and event, an ``ontime`` variable, a spawn's machine and start state) are
errors; unreachable states, machines never spawned, unused events and ignored duplicate spawns
are warnings. Names resolve lexically, exactly as the interpreter resolves them. For the
warnings, a misspelt name is taken to mean its "did you mean" suggestion, so that one typo
gives one diagnostic rather than an error plus an unreachable state or an unused event.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field

from .errors import Codes, Diagnostic, Span
from .syntax import Event, Machine, Program, Spawn, State, Transition

MAX_LISTED = 12


def check(program: Program) -> list[Diagnostic]:
    """Every static problem of `program`, ordered by position in the text."""
    checker = _Checker(program)
    checker.run()
    return sorted(checker.diagnostics, key=lambda d: (d.line, d.column, d.message))


def closest(wanted: str, names: Sequence[str]) -> str | None:
    """The one of `names` that `wanted` is most likely a misspelling of, if any."""
    close = difflib.get_close_matches(wanted, list(names), n=1, cutoff=0.6)
    return close[0] if close else None


def did_you_mean(wanted: str, names: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of `names`, or an empty string."""
    close = closest(wanted, names)
    return f" (did you mean '{close}'?)" if close else ""


def listing(names: Sequence[str]) -> str:
    """Names for a hint, in declaration order: ``a, b, c`` (shortened when very long)."""
    shown = list(dict.fromkeys(names))
    if len(shown) > MAX_LISTED:
        return ", ".join(shown[:MAX_LISTED]) + f", ... ({len(shown) - MAX_LISTED} more)"
    return ", ".join(shown)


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


@dataclass(slots=True)
class _Checker:
    """One pass over a program, collecting diagnostics (see `check`)."""

    program: Program
    diagnostics: list[Diagnostic] = field(default_factory=list)
    places: dict[str, _Place | None] = field(default_factory=dict)

    def run(self) -> None:
        for machine in self.program.machines:
            self._place(machine, None)
        used: set[tuple[str, str]] = set()
        for machine in self.program.all_machines():
            for transition in machine.transitions:
                self._transition(machine, transition, used)
        sites = list(self._spawn_sites())
        for site in sites:
            self._spawn(site)
        self._duplicate_spawns(sites)
        self._reachability(sites)
        self._unused_events(used)

    # -- reporting -------------------------------------------------------------------------

    def report(self, severity: str, message: str, span: Span, hint: str | None = None,
               *, code: str) -> None:
        width = span.end_column - span.column if span.end_line == span.line else 1
        self.diagnostics.append(Diagnostic(
            severity, message, span.line, span.column, self.program.filename,
            self.program.source, max(width, 1), hint, code, span,
        ))

    @staticmethod
    def name_span(node: Machine | State | Event) -> Span:
        """The span of a clause's name (the clause's start if it has none)."""
        if node.name_span is not None:
            return node.name_span
        return Span.point(node.span.line, node.span.column)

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
            event = candidate.event(name)
            if event is not None:
                return candidate, event
        return None

    def variables_in_scope(self, machine: Machine) -> list[str]:
        names = [var.name for scope in self.chain(machine) for var in scope.variables]
        return names + [var.name for var in self.program.variables]

    def declared_in(self, name: str, names: Callable[[Machine], list[str]]) -> Machine | None:
        """The first machine, in textual order, that declares `name` (per `names`)."""
        return next((m for m in self.program.all_machines() if name in names(m)), None)

    def spawnable(self, owner: tuple[Machine, State] | None) -> list[Machine]:
        """The machines a spawn in `owner`'s onentry can name, innermost first: nested in the
        state, nested in an enclosing state, then the top-level machines."""
        found: list[Machine] = []
        while owner is not None:
            machine, state = owner
            found.extend(state.machines)
            place = self.places.get(machine.path)
            owner = (place.machine, place.state) if place is not None else None
        return found + list(self.program.machines)

    # -- transitions -----------------------------------------------------------------------

    def _transition(
        self, machine: Machine, transition: Transition, used: set[tuple[str, str]]
    ) -> None:
        states = [state.name for state in machine.states]
        label = transition.label()
        if transition.source is not None and transition.source not in states:
            assert transition.source_span is not None
            self.report(
                "error", f"unknown source state '{transition.source}' in transition '{label}'",
                transition.source_span, _states_hint(machine, transition.source),
                code=Codes.MISSING_STATE,
            )
        if transition.target not in states:
            self.report(
                "error", f"unknown state '{transition.target}' in transition '{label}'",
                transition.target_span, _states_hint(machine, transition.target),
                code=Codes.MISSING_STATE,
            )
        trigger = transition.trigger
        span = transition.trigger_span or transition.span
        if transition.kind in ("on", "wildcard") and isinstance(trigger, str):
            self._event(machine, trigger, label, span, used)
        elif transition.kind == "ontime" and isinstance(trigger, str):
            self._timeout(machine, trigger, label, span)

    def _event(self, machine: Machine, name: str, label: str, span: Span,
               used: set[tuple[str, str]]) -> None:
        """A named trigger: mark the event it resolves to (or most likely means) as used."""
        resolved = self.resolve_event(machine, name)
        if resolved is not None:
            used.add((resolved[0].path, name))
            return
        names = [event.name for scope in self.chain(machine) for event in scope.events]
        guess = closest(name, names)
        meant = self.resolve_event(machine, guess) if guess is not None else None
        if meant is not None:
            used.add((meant[0].path, meant[1].name))
        hint = (
            f"events in scope: {listing(names)}{did_you_mean(name, names)}" if names
            else f"no events are declared in machine '{machine.name}' or around it"
        )
        owner = self.declared_in(name, lambda m: [e.name for e in m.events])
        if owner is not None:
            hint = (f"event '{name}' is declared in machine '{owner.path}', out of scope "
                    "here: a machine sees its own events and those of the machines around it")
        self.report("error", f"unknown event '{name}' in transition '{label}'", span, hint,
                    code=Codes.MISSING_EVENT)

    def _timeout(self, machine: Machine, name: str, label: str, span: Span) -> None:
        """``ontime NAME``: NAME must be a variable in scope."""
        names = self.variables_in_scope(machine)
        if name in names:
            return
        hint = (
            f"variables in scope: {listing(names)}{did_you_mean(name, names)}" if names
            else "no variables are in scope; declare one with (var NAME := [ms])"
        )
        owner = self.declared_in(name, lambda m: [v.name for v in m.variables])
        if owner is not None:
            hint = (f"variable '{name}' is declared in machine '{owner.path}', out of scope "
                    "here: a machine sees its own variables, those of the machines around it "
                    "and the globals")
        self.report(
            "error", f"unknown variable '{name}' in the timeout of transition '{label}'",
            span, hint, code=Codes.MISSING_VARIABLE,
        )

    # -- spawns ----------------------------------------------------------------------------

    def _spawn_sites(self) -> Iterator[_SpawnSite]:
        for spawn in self.program.spawns:
            yield self._site(spawn, None)
        for machine in self.program.all_machines():
            for state in machine.states:
                for item in state.onentry:
                    if isinstance(item, Spawn):
                        yield self._site(item, (machine, state))

    def _site(self, spawn: Spawn, owner: tuple[Machine, State] | None) -> _SpawnSite:
        in_scope = {m.name: m for m in reversed(self.spawnable(owner))}  # innermost wins
        found = in_scope.get(spawn.machine)
        guess = closest(spawn.machine, list(in_scope))
        intended = found or (in_scope[guess] if guess is not None else None)
        start = None
        if intended is not None:
            states = [state.name for state in intended.states]
            start = spawn.state if spawn.state in states else closest(spawn.state, states)
        return _SpawnSite(spawn, owner, found, intended, start)

    def _spawn(self, site: _SpawnSite) -> None:
        spawn, machine = site.spawn, site.machine
        if machine is None:
            names = [m.name for m in self.spawnable(site.owner)]
            hint = f"machines in scope: {listing(names)}" if names else "no machines are in scope"
            hint += did_you_mean(spawn.machine, names)
            elsewhere = [m for m in self.program.all_machines() if m.name == spawn.machine]
            if elsewhere:
                place = self.places.get(elsewhere[0].path)
                where = f"'{place.machine.path}/{place.state.name}'" if place else "top level"
                hint = (f"machine '{spawn.machine}' is declared in state {where} and can only "
                        "be spawned from there or from states nested in it")
            self.report("error", f"spawn of unknown machine '{spawn.machine}'",
                        spawn.machine_span, hint, code=Codes.MISSING_MACHINE)
        elif machine.state(spawn.state) is None:
            self.report(
                "error", f"spawn of machine '{machine.name}' in unknown state '{spawn.state}'",
                spawn.state_span, _states_hint(machine, spawn.state), code=Codes.MISSING_STATE,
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
        for machine in self.program.all_machines():
            if not machine.states:
                continue
            if not any((machine.path, state.name) in reached for state in machine.states):
                if machine.path not in spawned:
                    self.report(
                        "warning", f"machine '{machine.name}' is never spawned",
                        self.name_span(machine), _spawn_hint(machine, self.places),
                        code=Codes.UNSPAWNED_MACHINE,
                    )
                continue  # spawned only from unreachable places: reported there
            for state in machine.states:
                if (machine.path, state.name) not in reached:
                    self.report(
                        "warning", f"unreachable state '{state.name}' in machine "
                        f"'{machine.name}'", self.name_span(state),
                        f"no spawn of '{machine.name}' starts in it and no transition from "
                        "a reachable state leads to it", code=Codes.UNREACHABLE_STATE,
                    )

    def _reached(self, sites: list[_SpawnSite]) -> set[tuple[str, str]]:
        """(machine path, state) pairs reachable from the top-level spawns: spawns start
        machines, transitions from reached states reach their targets, wildcards reach
        theirs from any reached state, and a reached state's onentry spawns run."""
        inner: dict[tuple[str, str], list[_SpawnSite]] = {}
        for site in sites:
            if site.owner is not None:
                inner.setdefault((site.owner[0].path, site.owner[1].name), []).append(site)
        machines = {machine.path: machine for machine in self.program.all_machines()}
        reached: set[tuple[str, str]] = set()
        pending = [site for site in sites if site.owner is None]
        work: list[tuple[str, str]] = []
        while pending or work:
            for site in pending:
                if site.intended is not None and site.start is not None:
                    work.append((site.intended.path, site.start))
            pending = []
            while work:
                key = work.pop()
                if key in reached:
                    continue
                reached.add(key)
                pending.extend(inner.get(key, ()))
                machine = machines[key[0]]
                for transition in machine.transitions:
                    source, target = _intended_ends(machine, transition)
                    if target is not None and (transition.kind == "wildcard" or source == key[1]):
                        work.append((machine.path, target))
        return reached

    def _unused_events(self, used: set[tuple[str, str]]) -> None:
        for machine in self.program.all_machines():
            for event in machine.events:
                if (machine.path, event.name) not in used:
                    self.report(
                        "warning", f"unused event '{event.name}' in machine '{machine.name}'",
                        self.name_span(event),
                        "no transition of this machine or of a machine nested in it uses it",
                        code=Codes.UNUSED_EVENT,
                    )


def _intended_ends(machine: Machine, transition: Transition) -> tuple[str | None, str | None]:
    """The source and target states a transition most likely means (misspellings read as
    their suggestion; None where nothing is close)."""
    names = [state.name for state in machine.states]

    def meant(name: str) -> str | None:
        return name if name in names else closest(name, names)

    source = None if transition.source is None else meant(transition.source)
    return source, meant(transition.target)


def _states_hint(machine: Machine, wanted: str) -> str:
    names = [state.name for state in machine.states]
    if not names:
        return f"machine '{machine.name}' has no states"
    return f"machine '{machine.name}' has states: {listing(names)}{did_you_mean(wanted, names)}"


def _spawn_hint(machine: Machine, places: dict[str, _Place | None]) -> str:
    start = machine.states[0].name
    place = places.get(machine.path)
    if place is None:
        return f"start it with (spawn {machine.name} {start}) at top level or in an onentry"
    return (f"start it from state '{place.state.name}': "
            f"(onentry (spawn {machine.name} {start}))")
