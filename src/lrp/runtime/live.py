"""Applying a live update (paper section 4.1, rules U1-U5): parse, plan, swap, migrate.

`LiveUpdates` is the part of `Interpreter` that applies an `UpdatePlan` (see `planner`):
the decision is made there, purely; here the plan's effects happen on the run, in order:
the new program version is swapped in (one assignment), live instances move onto it under
their new paths, removed instances are discarded, variables are dropped, renamed and
(re)initialised, local restarts happen, removed top-level spawns stop and missing ones start.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ..language.blocks import block_warnings, has_warnings, warned
from ..language.diff import Element
from ..language.errors import LRPSyntaxError
from ..language.incremental import reparse
from ..language.modules import link
from ..language.parser import parse
from ..language.positions import memos, origin
from ..language.syntax import Block, Program, Spawn, State, Var
from .instances import Instance
from .planner import LiveInstance, UpdatePlan, plan_update
from .records import Notification, NotificationKind, Record, UpdateResult
from .values import expected_program
from .version import ProgramVersion

if TYPE_CHECKING:
    from .breakpoints import Breakpoints
    from .steplock import StepLock


class LiveUpdates:
    """The live-update half of `Interpreter` (a mixin: it acts on the interpreter's own run)."""

    update_policy: str
    breakpoints: Breakpoints
    roots: list[Instance]
    _version: ProgramVersion
    _globals: dict[str, Any]
    _lock: StepLock
    _busy: bool

    if TYPE_CHECKING:  # provided by Interpreter
        def time(self) -> float: ...
        def instances(self) -> list[Instance]: ...
        def _claim(self, what: str) -> None: ...
        def _publish(self) -> None: ...
        def _drop_breakpoints(self, old: ProgramVersion | None = None,
                              renamed: Sequence[tuple[str, str, str]] = ()) -> None: ...
        def _break(self) -> None: ...
        def _released(self) -> None: ...
        def _emit(self, record: Record | Notification | UpdateResult) -> None: ...
        def _swap(self, version: ProgramVersion, *, changed: bool) -> None: ...
        def _restart(self, reason: str) -> None: ...
        def _enter(self, instance: Instance, state: State) -> None: ...
        def _exit(self, instance: Instance) -> None: ...
        def _spawn_root(self, spawn: Spawn) -> None: ...
        def _stop_root(self, root: Instance) -> None: ...
        def _notify(self, kind: str, message: str, path: str, site: object,
                    line: int | None = None, column: int | None = None,
                    severity: str = "error", file: str | None = None) -> None: ...
        def _init_variables(self, variables: tuple[Var, ...], instance: Instance | None,
                            target: dict[str, Any], where: str,
                            declared: tuple[Var, ...] | None = None) -> None: ...

    def update(self, source: str | Program) -> UpdateResult:
        """Replace the program while it runs, between steps; see docs/live-updates.md.

        Never raises for a bad program: a syntax error leaves everything as it was and is
        reported in the result.
        """
        if not isinstance(source, str | Program):
            raise TypeError(expected_program("update()", source))
        with self._lock:
            self._claim("update()")
            try:
                old = self._version
                result = self._update(source)
                if result.applied:
                    self._drop_breakpoints(old, result.renamed)
                if self.breakpoints.hits:
                    self._break()
                self._publish()
                self._emit(result)
            finally:
                self._busy = False
            self._released()
            return result

    def _update(self, source: str | Program) -> UpdateResult:
        now = self.time()
        old = self._version
        try:
            program = source if isinstance(source, Program) else _reread(old.program, source)
        except LRPSyntaxError as error:
            return UpdateResult(False, error, time=now)
        except RecursionError:  # nesting deeper than the parser's recursion can follow
            too_deep = LRPSyntaxError("the program nests too deeply to be parsed", 1, 1,
                                      filename=old.program.filename, source=str(source))
            return UpdateResult(False, too_deep, time=now)
        new = ProgramVersion.of(program, old)
        live = [
            LiveInstance(i.path, i.machine.path, i.state.name,
                         i.owner.path if i.owner is not None else None)
            for i in self.instances()
        ]
        plan = plan_update(old, new, live, self.update_policy)
        self._apply(plan, new)
        self._report_python_warnings(_new_blocks(plan, new))
        added, removed, changed = plan.changes.listed()
        return UpdateResult(
            True, None, added, removed, changed, list(plan.renamed),
            [restart.entry() for restart in plan.restarts], time=now,
        )

    def _report_python_warnings(self, blocks: Sequence[Block]) -> None:
        """Python's compile warnings in these blocks (which have some), as warnings at their
        line and column."""
        program = self._version.program
        found: list[tuple[str, int, int, str]] = []
        for block in blocks:
            source = program.source_of(block.span)  # a module's block: its file's text
            if source is not None:
                found.extend((block.span.file or "", line, column, message)
                             for message, line, column in block_warnings(block, source))
        for file, line, column, message in sorted(found):
            self._notify(NotificationKind.PYTHON_WARNING, f"Python {message} in block",
                         "", ("python-warning", file, line, column, message), line, column,
                         severity="warning", file=file or None)

    # -- applying a plan -------------------------------------------------------------------

    def _apply(self, plan: UpdatePlan, new: ProgramVersion) -> None:
        self._swap(new, changed=not plan.changes.empty)
        if plan.restarts_program:
            self._restart(plan.restarts[0].reason)
            return
        by_path = {instance.path: instance for instance in self.instances()}
        # First move every instance onto the new program, running no user code, so the run is
        # consistent even if an initialiser below raises KeyboardInterrupt.
        for move in plan.moves:
            instance = by_path[move.path]
            machine = new.index.machines.get(move.machine)
            if machine is not None:
                instance.machine = machine
                if move.state is not None:
                    instance.state = new.index.states[move.machine][move.state]
        _relabel(by_path, plan)
        acted = {restart.path: restart for restart in plan.restarts}
        for restart in plan.restarts:
            if restart.action == "stopped":
                self._discard(by_path[restart.path], restart.new_path, restart.reason)
        for root in self.roots:
            _rename_paths(root)
        self._migrate_variables(plan, [by_path[p] for p in acted if p in by_path])
        for restart in plan.restarts:
            instance = by_path[restart.path]
            if restart.action == "reentered":
                self._prune(instance, new)
                self._exit(instance)
                self._enter(instance, instance.state)
            elif restart.action == "restarted":
                assert restart.start is not None
                self._restart_instance(instance, restart.start, restart.reason)
        for machine_path in plan.stop_roots:
            for root in tuple(self.roots):
                if root.machine.path == machine_path:
                    self._stop_root(root)
        if plan.start_roots:
            # Added top-level spawns start now; so does one that could not start before (its
            # machine or start state was missing) and now may: only restarts re-run the others.
            for spawn in new.program.spawns:
                if all(root.machine.path != spawn.machine for root in self.roots):
                    self._spawn_root(spawn)

    def _discard(self, instance: Instance, path: str, reason: str) -> None:
        """Remove an instance without exit actions: its text is gone."""
        siblings = instance.owner.children if instance.owner is not None else self.roots
        if instance in siblings:
            siblings.remove(instance)
        self._emit(Record("stop", self.time(), path, message=reason))
        self._notify(NotificationKind.INSTANCE_STOPPED, f"instance '{path}' stopped: {reason}",
                     path, ("stopped", path), severity="warning")

    def _prune(self, instance: Instance, new: ProgramVersion) -> None:
        """Discard, without exit actions, the instances below `instance` whose machine or
        active state the new program lacks: their onexit text is gone."""
        kept = []
        for child in instance.children:
            states = new.index.states.get(child.machine.path, {})
            if new.index.machines.get(child.machine.path) is not child.machine or (
                states.get(child.state.name) is not child.state
            ):
                self._emit(Record("stop", self.time(), child.path))
            else:
                self._prune(child, new)
                kept.append(child)
        instance.children = kept

    def _restart_instance(self, instance: Instance, start: Spawn, reason: str) -> None:
        """Discard the children, initialise the variables afresh, enter the start state."""
        instance.children = []
        instance.variables.clear()
        instance.last_transition = None
        self._emit(Record("restart", self.time(), instance.path, message=reason))
        machine = instance.machine
        self._init_variables(machine.variables, instance, instance.variables,
                             f" of machine '{machine.name}'")
        self._enter(instance, self._version.index.states[machine.path][start.state])

    def _migrate_variables(self, plan: UpdatePlan, skipped: list[Instance]) -> None:
        """Drop removed variables, carry renamed ones, then (re)initialise new and changed
        ones: globals once, then in every live instance that goes on, in textual order."""
        skip = {id(instance) for root in skipped for instance in root.walk()}
        live = [i for i in self.instances() if id(i) not in skip]
        for element in plan.drop_variables:
            if not element.machine:
                self._globals.pop(element.name, None)
            for instance in live:
                if instance.machine.path == element.machine:
                    instance.variables.pop(element.name, None)
        for element, old_name in plan.rename_variables:
            scopes = [self._globals] if not element.machine else [
                i.variables for i in live if i.machine.path == element.machine
            ]
            for scope in scopes:
                if old_name in scope:
                    scope[element.name] = scope.pop(old_name)
        fresh = plan.init_variables
        if not fresh:
            return
        program = self._version.program
        renewed = tuple(v for v in program.variables if _var(v, "") in fresh)
        self._init_variables(renewed, None, self._globals, "", program.variables)
        for instance in live:
            machine = instance.machine
            renewed = tuple(v for v in machine.variables if _var(v, machine.path) in fresh)
            if renewed:
                self._init_variables(renewed, instance, instance.variables,
                                     f" of machine '{machine.name}'", machine.variables)


def _new_blocks(plan: UpdatePlan, new: ProgramVersion) -> list[Block]:
    """The blocks with Python warnings among those of the elements an update added or
    changed. Most blocks have none, and whether one has is read from the block the parser
    made (`origin`): a moved block's code is moved only when read. A machine split in two
    adds thousands of states: whether each has such blocks is computed once for the state
    the parser made and its moved copies (`memos`), and the diff's listings are read by
    scope, without making an element of each."""
    found: list[Block] = []
    inline: set[str] = set()  # machines with added transitions: their inline events
    states, machines = new.index.states, new.index.machines
    added, _, changed = plan.changes.listings
    for listing in (added, changed):
        for kind, path, names in listing.scopes():
            if kind == "state":  # the most numerous when a machine moves
                scope = states.get(path, _NO_STATES)
                listed = [scope[name] for name in names if name in scope]
                for state, has in zip(listed, memos(listed, has_warnings), strict=True):
                    if has:
                        _warned_state_blocks(state, found)
            elif kind == "transition":
                inline.add(path)
            elif kind == "var":
                machine = machines.get(path)
                scope_vars = machine.variables if machine is not None else new.program.variables
                found.extend(var.init for var in scope_vars
                             if var.name in names and warned(var.init))
            elif kind == "event" and (machine := machines.get(path)) is not None:
                for name in names:
                    event = machine.event(name)
                    if event is not None and warned(event.block):
                        found.append(event.block)
    for path in inline:
        if path in machines:
            found.extend(t.trigger for t in machines[path].transitions
                         if type(t.trigger) is Block and warned(t.trigger))
    return found


def _warned_state_blocks(state: State, found: list[Block]) -> None:
    """The blocks of `state` that have Python warnings, read from its origin's (whose
    fields are set) so that a moved state's blocks are moved only when they have some."""
    parsed = origin(state)
    if parsed.running is not None and warned(parsed.running):
        found.append(state.running)  # type: ignore[arg-type]  # as its origin's
    if parsed.onexit is not None and warned(parsed.onexit):
        found.append(state.onexit)  # type: ignore[arg-type]
    for position, item in enumerate(parsed.onentry):
        if type(item) is Block and warned(item):
            found.append(state.onentry[position])  # type: ignore[arg-type]


_NO_STATES: dict[str, State] = {}


def _var(var: Var, machine: str) -> Element:
    return Element("var", machine, var.name)


def _relabel(by_path: dict[str, Instance], plan: UpdatePlan) -> None:
    """An unnamed last transition (``source->target``) names renamed states anew."""
    renamed: dict[tuple[str, str], str] = {}
    for kind, old, new in plan.renamed:
        if kind == "state":
            machine, _, name = new.rpartition("/")
            renamed[(machine, old.rpartition("/")[2])] = name
    if not renamed:
        return
    for instance in by_path.values():
        label = instance.last_transition
        if label is not None and "->" in label:
            machine = instance.machine.path
            instance.last_transition = "->".join(
                renamed.get((machine, name), name) for name in label.split("->", 1))


def _rename_paths(instance: Instance) -> None:
    """Recompute instance paths from the (possibly renamed) machines and states."""
    owner = instance.owner
    instance.path = (f"{owner.state_path}/{instance.machine.name}" if owner is not None
                     else instance.machine.name)
    for child in instance.children:
        _rename_paths(child)


def _reread(old: Program, text: str) -> Program:
    """The program of an edited text: re-read incrementally, and linked with its modules
    when it imports any (a linked program is re-read whole: its spans span several files)."""
    if old.modules:
        return link(parse(text, old.filename))
    return link(reparse(old, text))
