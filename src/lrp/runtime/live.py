"""Live program updates (paper section 4.1, rules U1-U5): diff, decide, migrate the run.

An update restarts the run only when a state active in a live instance is removed or its
onentry changed, or the machine of a live instance is removed. Otherwise the run continues:
active states, timers and variable values are kept; new and changed variables are
(re)initialised in every live instance; added top-level spawns start (as do those that
failed to start before and now can), removed ones stop.
Unlike the paper, a changed `running` or `onexit` of an active state is hot-swapped.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..language.diff import Element, ProgramDiff, StateContent, diff_elements, elements
from ..language.errors import LRPSyntaxError
from ..language.incremental import reparse
from ..language.syntax import Program
from .records import UpdateResult

if TYPE_CHECKING:
    from .interpreter import Interpreter


def restart_reason(interpreter: Interpreter, changes: ProgramDiff) -> str | None:
    """Why this change needs a restart (U3), naming the element; None to continue."""
    removed = set(changes.removed)
    changed = set(changes.changed)
    for instance in interpreter.instances():
        machine = Element("machine", instance.machine.path)
        if machine in removed:
            return (
                f"machine '{instance.machine.path}' of live instance '{instance.path}' was removed"
            )
        state = Element("state", f"{instance.machine.path}/{instance.state.name}")
        if state in removed:
            return f"active state '{instance.state_path}' was removed"
        if state in changed:
            before, after = changes.old[state], changes.new[state]
            assert isinstance(before, StateContent) and isinstance(after, StateContent)
            if before.onentry != after.onentry:
                return f"the onentry of active state '{instance.state_path}' changed"
    return None


def apply_update(interpreter: Interpreter, source: str | Program) -> UpdateResult:
    """Replace the interpreter's program, between steps; never raises for bad programs."""
    now = interpreter.time()
    old = interpreter.program
    try:
        new = source if isinstance(source, Program) else reparse(old, source)
    except LRPSyntaxError as error:
        return UpdateResult(False, False, "syntax error", error, time=now)
    except RecursionError:  # nesting deeper than the parser's recursion can follow
        too_deep = LRPSyntaxError("the program nests too deeply to be parsed", 1, 1,
                                  filename=old.filename, source=str(source))
        return UpdateResult(False, False, "syntax error", too_deep, time=now)
    if interpreter._elements is None:
        interpreter._elements = elements(old)
    new_elements = elements(new)
    changes = diff_elements(interpreter._elements, new_elements)
    names = (
        tuple(map(str, changes.added)),
        tuple(map(str, changes.removed)),
        tuple(map(str, changes.changed)),
    )
    reason = restart_reason(interpreter, changes)
    interpreter._set_program(new, changed=not changes.empty)
    interpreter._elements = new_elements
    if reason is not None:
        interpreter._restart(reason)
        return UpdateResult(True, True, reason, None, *names, time=now)
    _migrate(interpreter, changes)
    return UpdateResult(True, False, None, None, *names, time=now)


def _migrate(interpreter: Interpreter, changes: ProgramDiff) -> None:
    """U4: carry the run over to the new program without restarting it."""
    program = interpreter.program
    index = interpreter._index
    fresh = set(changes.added) | set(changes.changed)
    gone = set(changes.removed)
    globals_ = interpreter._evaluator.globals
    for element in gone:
        if element.kind == "var" and ":" not in element.key:
            globals_.pop(element.key, None)
    live = interpreter.instances()
    # First move every instance onto the new program, running no user code, so the run is
    # consistent even if an initialiser below raises KeyboardInterrupt.
    for instance in live:
        machine = index.machines[instance.machine.path]
        instance.machine = machine
        instance.state = index.states[machine.path][instance.state.name]
        prefix = f"{machine.path}:"
        for name in list(instance.variables):
            if Element("var", prefix + name) in gone:
                del instance.variables[name]
    renewed = tuple(var for var in program.variables if Element("var", var.name) in fresh)
    interpreter._init_variables(renewed, None, globals_, "")
    for instance in live:
        machine = instance.machine
        prefix = f"{machine.path}:"
        renewed = tuple(v for v in machine.variables if Element("var", prefix + v.name) in fresh)
        interpreter._init_variables(renewed, instance, instance.variables,
                                    f" of machine '{machine.name}'")
    for element in gone:
        if element.kind == "spawn":
            for root in tuple(interpreter.roots):
                if root.machine.path == element.key:
                    interpreter._stop_root(root)
    # Added top-level spawns start now; so does one that could not start before (its
    # machine or start state was missing) and now may: only restarts re-run the others.
    for spawn in program.spawns:
        if all(root.machine.path != spawn.machine for root in interpreter.roots):
            interpreter._spawn_root(spawn)
