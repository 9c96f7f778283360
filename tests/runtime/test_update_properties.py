"""Properties of live updates with renames (hypothesis), under both policies.

Random programs (the generators of `test_properties`) take random sequences of edits that
include renames of states, machines, variables and events, with or without their references.
After every update each live instance has exactly one active state that exists in the
current program, and the structural diff agrees with the full element sets; under `local`,
an edit inside one machine leaves every instance outside that machine's subtree with its
state, variables and timer as they were.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.diff import Element, ProgramDiff, diff, diff_elements, elements
from lrp.language.syntax import Program
from lrp.runtime.renames import same_content

from .test_properties import (
    EVENTS,
    MACHINES,
    STATES,
    VARS,
    Structure,
    all_machines,
    check_invariants,
    mutate,
    programs,
    render,
)


def _spawns_of(program: Structure, target: Structure) -> list[Structure]:
    """The spawns that surely start `target`: the top-level ones for a top-level machine,
    else those in the onentry of the state it is nested in."""
    if any(machine is target for machine in program["machines"]):
        return list(program["spawns"])
    for machine in all_machines(program):
        for state in machine["states"]:
            if any(nested is target for nested in state["machines"]):
                return [item for item in state["onentry"] if isinstance(item, dict)]
    return []


def rename(data: st.DataObject, program: Structure, machine: Structure) -> None:
    """Rename a state, the machine, a variable or an event of `machine`; sometimes its
    references (transitions, spawns) are renamed by the same edit, sometimes not."""
    along = data.draw(st.booleans())
    kind = data.draw(st.sampled_from(("state", "machine", "var", "event")))
    if kind == "state":
        state = data.draw(st.sampled_from(machine["states"]))
        used = {s["name"] for s in machine["states"]}
        new = _fresh(data, (*STATES, state["name"] + "r"), used)
        if new is None:
            return
        old, state["name"] = state["name"], new
        if along:
            for transition in machine["transitions"]:
                for end in ("source", "target"):
                    if transition[end] == old:
                        transition[end] = new
            for spawn in _spawns_of(program, machine):
                if spawn["machine"] == machine["name"] and spawn["state"] == old:
                    spawn["state"] = new
    elif kind == "machine":
        old = machine["name"]
        siblings = _siblings(program, machine)
        new = _fresh(data, (*MACHINES, old + "r"), siblings)
        if new is None:
            return
        if along:
            for spawn in _spawns_of(program, machine):
                if spawn["machine"] == old:
                    spawn["machine"] = new
        machine["name"] = new
    elif kind == "var" and machine["vars"]:
        old = data.draw(st.sampled_from(sorted(machine["vars"])))
        new = _fresh(data, (*VARS, "z"), machine["vars"])
        if new is not None:
            machine["vars"][new] = machine["vars"].pop(old)
    elif kind == "event" and machine["events"]:
        old = data.draw(st.sampled_from(sorted(machine["events"])))
        new = _fresh(data, (*EVENTS, "g"), machine["events"])
        if new is None:
            return
        machine["events"][new] = machine["events"].pop(old)
        if along:
            for transition in machine["transitions"]:
                if transition["trigger"] == old:
                    transition["trigger"] = new



def _fresh(data: st.DataObject, candidates: tuple[str, ...], used: Collection[str]) -> str | None:
    """A name drawn from `candidates` that is not in `used`; None when every one is taken (a
    machine whose every event name is in use, say: then there is nothing to rename to)."""
    free = [name for name in candidates if name not in used]
    return data.draw(st.sampled_from(free)) if free else None


def _siblings(program: Structure, target: Structure) -> set[str]:
    """The names of the machines declared beside `target` (its own included)."""
    if any(machine is target for machine in program["machines"]):
        return {machine["name"] for machine in program["machines"]}
    for machine in all_machines(program):
        for state in machine["states"]:
            if any(nested is target for nested in state["machines"]):
                return {nested["name"] for nested in state["machines"]}
    return {target["name"]}


def machine_path_of(program: Structure, target: Structure) -> str | None:
    """The lexical path of a machine of the structure, as the parser will name it."""

    def visit(machine: Structure, prefix: str) -> str | None:
        path = f"{prefix}{machine['name']}"
        if machine is target:
            return path
        for state in machine["states"]:
            for nested in state["machines"]:
                found = visit(nested, f"{path}/{state['name']}/")
                if found is not None:
                    return found
        return None

    for machine in program["machines"]:
        found = visit(machine, "")
        if found is not None:
            return found
    return None


def accounted(changes: ProgramDiff, before: Program, after: Program) -> bool:
    """The old elements, moved by the renamed pairs and less the removed ones, plus the
    added and changed ones, are exactly the new elements."""
    moves = sorted(((old.key, new.key) for old, new in changes.renamed),
                   key=lambda pair: -len(pair[0]))

    def moved(path: str) -> str:
        for old, new in moves:
            if path == old or path.startswith(old + "/"):
                return new + path[len(old):]
        return path

    removed = set(changes.removed)
    rebuilt = {}
    for element, content in elements(before).items():
        if element not in removed:
            rebuilt[Element(element.kind, moved(element.machine), element.name)] = content
    rebuilt.update({key: changes.new[key] for key in (*changes.added, *changes.changed)})
    return rebuilt == elements(after)


def outside(it: lrp.Interpreter, machine_path: str) -> dict[str, tuple[Any, ...]]:
    """The instances outside the subtree of the machine at `machine_path`: state, variables
    and entry time by path."""
    kept: dict[str, tuple[Any, ...]] = {}

    def visit(instance: Any) -> None:
        machine = instance.machine.path
        if machine == machine_path or machine.startswith(machine_path + "/"):
            return  # the edited machine's instances, and everything below them
        kept[instance.path] = (instance.state.name, dict(instance.variables),
                               instance.entered_at)
        for child in instance.children:
            visit(child)

    for root in it.roots:
        visit(root)
    return kept


@pytest.mark.parametrize("policy", ["local", "paper"])
@settings(max_examples=50, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(initial=programs(), data=st.data())
def test_random_edits_with_renames_keep_every_instance_in_one_existing_state(
    policy: str, initial: Structure, data: st.DataObject
) -> None:
    clock = lrp.ManualClock()
    it = lrp.Interpreter(render(initial), clock=clock, update_policy=policy)
    program = initial
    for _ in range(data.draw(st.integers(1, 8))):
        if data.draw(st.booleans()):
            rename(data, program, data.draw(st.sampled_from(all_machines(program))))
        else:
            mutate(data, program)
        before = it.program
        result = it.update(render(program))
        assert result.applied, result.error
        check_invariants(it)
        # the structural diff lists exactly what comparing the full element sets lists
        full = diff_elements(elements(before), elements(it.program))
        fast = diff(before, it.program)
        assert (fast.added, fast.removed, fast.changed) == (full.added, full.removed,
                                                            full.changed)
        # with the rename rule, the renamed containers move what they hold: nothing else
        # is missing or extra
        assert accounted(diff(before, it.program, same_content), before, it.program)
        clock.advance(data.draw(st.integers(0, 300)))
        it.step()
        check_invariants(it)


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(initial=programs(), data=st.data())
def test_under_local_an_edit_of_one_machine_leaves_every_other_instance_as_it_was(
    initial: Structure, data: st.DataObject
) -> None:
    clock = lrp.ManualClock()
    it = lrp.Interpreter(render(initial), clock=clock)
    program = initial
    for _ in range(data.draw(st.integers(1, 6))):
        clock.advance(data.draw(st.integers(0, 300)))
        it.step()
        machine = data.draw(st.sampled_from(all_machines(program)))
        path = machine_path_of(program, machine)
        assert path is not None
        before = outside(it, path)
        if data.draw(st.booleans()):
            rename(data, program, machine)
        else:
            edit_machine(data, program, machine)
        result = it.update(render(program))
        assert result.applied, result.error
        check_invariants(it)
        after = outside(it, path)
        # Re-entering a state runs its onexit and onentry, as a self-transition does, and
        # those blocks may assign the enclosing machines' variables: that is the program
        # acting, not the update losing anything. States and timers are kept regardless.
        ran_actions = any(action == "reentered" for _, action, _ in result.restarts)
        for instance, (state, variables, entered) in before.items():
            now_state, now_variables, now_entered = after.get(instance, (None, None, None))
            assert (now_state, now_entered) == (state, entered), (instance, result)
            if not ran_actions:
                assert now_variables == variables, (instance, result)


def edit_machine(data: st.DataObject, program: Structure, machine: Structure) -> None:
    """A `mutate` edit confined to one machine: no globals, no top-level spawns."""
    scratch = {"vars": dict(program["vars"]), "machines": [machine],
               "spawns": list(program["spawns"])}
    mutate(data, scratch)
    assert scratch["machines"] == [machine]
