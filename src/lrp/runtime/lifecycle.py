"""Instances starting, entering and leaving states: the effects a step or an update has.

`Lifecycle` is the part of `Interpreter` that makes the run's instances live (rules R5-R7):
the program's start, a spawn with its variables, a state's entry and exit with their
actions, and a transition fired. Which transition fires is decided by the step (the
compiled state, compiled.py); here it happens.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..language.syntax import Block, Machine, Program, Spawn, State, Transition, Var
from .instances import Instance, lexical_owners, recursion_problem
from .records import NotificationKind, Record, state_record, transition_record

if TYPE_CHECKING:
    from .evaluator import Evaluator
    from .execution import BlockRunner
    from .index import ProgramIndex
    from .notices import Notices
    from .time_control import TimeControl
    from .version import ProgramVersion

Kind = NotificationKind
MAX_DEPTH = 64  # nested instances; deeper spawns are refused (a machine spawning itself)


class Lifecycle:
    """Spawning, entering, exiting and firing (a mixin: it acts on the interpreter's run)."""

    roots: list[Instance]
    _entering: list[tuple[str, str]]  # (machine path, state) whose onentry runs
    _evaluator: Evaluator
    _blocks: BlockRunner
    _notices: Notices
    _times: TimeControl
    _version: ProgramVersion

    if TYPE_CHECKING:  # provided by Interpreter
        @property
        def program(self) -> Program: ...
        @property
        def _index(self) -> ProgramIndex: ...
        def _new_epoch(self) -> None: ...
        def _notify(self, kind: str, message: str, path: str, site: object,
                    line: int | None = None, column: int | None = None,
                    severity: str = "error", file: str | None = None) -> None: ...

    # -- running blocks ------------------------------------------------------------------

    def _run_block(self, block: Block, instance: Instance | None, where: str,
                   scopes: list[dict[str, Any]] | None = None,
                   globals_: dict[str, Any] | None = None) -> tuple[bool, Any]:
        """Run a block in an instance's scope (globals only for None); report failures.

        `scopes` and `globals_` replace the instance's scopes and the globals (R1)."""
        if instance is not None and scopes is None and globals_ is None:
            return self._blocks.run(block, instance, where)
        return self._blocks.run_with(block, instance, where, scopes, globals_)

    def _init_variables(self, variables: tuple[Var, ...], instance: Instance | None,
                        target: dict[str, Any], where: str,
                        declared: tuple[Var, ...] | None = None) -> None:
        """Initialise `variables` in textual order into `target` (E2: None on failure).

        With `declared` (the scope's variables, when some are re-initialised by an update),
        an initialiser sees only the variables declared before it in that scope (R1).
        """
        notices = self._notices
        for var in variables:
            where_var = f"initialiser of var '{var.name}'{where}"
            if declared is None:
                ok, value = self._run_block(var.init, instance, where_var)
            else:
                ok, value = self._run_hiding_later(var, declared, instance, target, where_var)
            target[var.name] = value
            if ok and notices.reported:  # a success clears problems (when there are some)
                notices.succeeded(var.init.span, instance.path if instance else "")

    def _run_hiding_later(self, var: Var, declared: tuple[Var, ...], instance: Instance | None,
                          target: dict[str, Any], where: str) -> tuple[bool, Any]:
        """Run `var`'s initialiser seeing, of its scope, only the variables declared before it
        (R1); what it assigns to those is written back."""
        earlier: list[str] = []
        for other in declared:
            if other.name == var.name:
                break
            earlier.append(other.name)
        visible = {name: target[name] for name in earlier if name in target}
        if instance is None:
            result = self._run_block(var.init, None, where, globals_=visible)
        else:
            result = self._run_block(var.init, instance, where,
                                     scopes=[visible, *instance.scopes[1:]])
        for name, value in visible.items():
            if target.get(name) is not value:
                target[name] = value
        return result

    # -- instances ---------------------------------------------------------------------

    def _start(self) -> None:
        """R5: initialise globals, then run each top-level spawn in order."""
        self._new_epoch()
        self._evaluator.globals.clear()
        self._init_variables(self.program.variables, None, self._evaluator.globals, "")
        self.roots = []
        for spawn in self.program.spawns:
            self._spawn_root(spawn)

    def _spawn_root(self, spawn: Spawn) -> None:
        machine = self._index.top_machines.get(spawn.machine)
        site = spawn.span
        if machine is None:
            self._notify(
                Kind.MISSING_MACHINE, f"spawn of unknown machine '{spawn.machine}'", "",
                site, spawn.machine_span.line, spawn.machine_span.column,
            )
            return
        if any(root.machine.path == machine.path for root in self.roots):
            self._notify(
                Kind.DUPLICATE_SPAWN, f"machine '{spawn.machine}' is already spawned at top "
                "level; this second spawn is ignored", "", site, spawn.span.line, spawn.span.column,
                severity="warning",  # ignored, nothing failed: as `lrp check` says
            )
            return
        self._spawn(spawn, machine, None, site)

    def _spawn(self, spawn: Spawn, machine: Machine, owner: Instance | None, site: object) -> None:
        """R6: a new instance of `machine` owned by `owner`: variables, then the start state."""
        index = self._version.index
        start = index.states[machine.path].get(spawn.state)
        where = owner.path if owner is not None else ""
        if start is None:
            self._notify(
                Kind.MISSING_STATE, f"spawn of machine '{machine.name}' in unknown start state "
                f"'{spawn.state}'", where, site, spawn.state_span.line, spawn.state_span.column,
            )
            return
        problem = recursion_problem(machine, start, owner, self._entering, MAX_DEPTH)
        if problem is not None:
            self._notify(Kind.RECURSIVE_SPAWN, problem, where, site,
                         spawn.span.line, spawn.span.column)
            return
        enclosing = index.enclosing_machines(machine.path)[1:]
        prefix = f"{owner.state_path}/" if owner is not None else ""
        instance = Instance(f"{prefix}{machine.name}", machine, owner,
                            lexical_owners(owner, enclosing))
        (owner.children if owner is not None else self.roots).append(instance)
        notices = self._notices
        if notices.step_records is not None or "spawn" not in notices.unheard:  # `heard`
            notices.emit(state_record("spawn", self._times.now(), instance.path, start.name))
        self._init_variables(machine.variables, instance, instance.variables,
                             f" of machine '{machine.name}'")
        self._enter(instance, start)

    def _enter(self, instance: Instance, state: State) -> None:
        """R6: the state becomes active, its timer starts, its onentry items run in order."""
        instance.state = state
        instance.plan = None  # its old state's: the next step prepares the new one's
        times = self._times
        frozen = times.frozen_at  # `times.now()`, written out: a transition's three times
        entered = instance.entered_at = (times.clock.now() if frozen is None else frozen) - \
            times.offset
        notices = self._notices
        if notices.step_records is not None or "enter" not in notices.unheard:  # `heard`
            notices.emit(state_record("enter", entered, instance.path, state.name))
        if not state.onentry:
            return
        self._entering.append((instance.machine.path, state.name))
        try:
            for item in state.onentry:
                if isinstance(item, Block):
                    self._blocks.act(item, instance, f"onentry of state '{state.name}'")
                else:
                    self._spawn_child(instance, state, item)
        finally:
            self._entering.pop()

    def _spawn_child(self, instance: Instance, state: State, spawn: Spawn) -> None:
        """An onentry spawn (R4, R6, E1): resolve the machine lexically, refuse duplicates."""
        machine = self._index.resolve_spawn(instance.machine.path, state, spawn.machine)
        if machine is None:
            self._notify(
                Kind.MISSING_MACHINE, f"spawn of unknown machine '{spawn.machine}' (not in "
                f"scope of state '{state.name}')", instance.path, spawn.span,
                spawn.machine_span.line, spawn.machine_span.column,
            )
        elif instance.children and any(child.machine.path == machine.path
                                       for child in instance.children):
            self._notify(
                Kind.DUPLICATE_SPAWN, f"machine '{spawn.machine}' already runs in state "
                f"'{state.name}'; this spawn is ignored", instance.path, spawn.span,
                spawn.span.line, spawn.span.column, severity="warning",
            )
        else:
            self._spawn(spawn, machine, instance, spawn.span)

    def _exit(self, instance: Instance) -> None:
        """R7: stop child instances (reverse spawn order, deepest first), then onexit."""
        notices = self._notices
        if instance.children:
            for child in reversed(instance.children):
                self._exit(child)
                if notices.step_records is not None or "stop" not in notices.unheard:
                    notices.emit(Record("stop", self._times.now(), child.path))
            instance.children = []
        state = instance.state
        if state.onexit is not None:
            self._blocks.act(state.onexit, instance, f"onexit of state '{state.name}'")
        if notices.step_records is None and "exit" in notices.unheard:
            return  # nobody hears exits (`lrp run` logs none): the record is not made
        times = self._times
        frozen = times.frozen_at  # `times.now()`, written out
        notices.emit(state_record("exit", (times.clock.now() if frozen is None else frozen) -
                                  times.offset, instance.path, state.name))

    def _stop_root(self, root: Instance) -> None:
        self._exit(root)
        self.roots.remove(root)
        self._notices.emit(Record("stop", self._times.now(), root.path))

    def _restart(self, reason: str) -> None:
        """Discard every instance without exit actions, then start afresh."""
        self.roots = []
        self._notices.emit(Record("restart", self._times.now(), "", message=reason))
        self._start()

    def _fire(self, instance: Instance, transition: Transition) -> None:
        """Fire `transition` (its target exists) from `instance`'s active state."""
        target = self._version.index.states[instance.machine.path][transition.target]
        self._transit(instance, target, transition.label(instance.state.name))

    def _transit(self, instance: Instance, target: State, label: str) -> None:
        """Fire the transition labelled `label` to `target` from `instance`'s active state
        (a compiled step knows both, compiled.py): exit, record, enter."""
        source = instance.state.name
        self._exit(instance)
        instance.last_transition = label
        times = self._times
        frozen = times.frozen_at  # `times.now()`, written out
        self._notices.emit(transition_record((times.clock.now() if frozen is None else
                                              frozen) - times.offset, instance.path,
                                             label, source, target.name))
        self._enter(instance, target)
