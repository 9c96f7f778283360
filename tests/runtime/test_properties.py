"""Properties (hypothesis): random programs, stepped under random live edits, never let an
exception escape, and after every step each live instance has exactly one active state that
exists in the current program.

Programs are drawn as small mutable structures over a fixed pool of names (so edits collide
with what runs: removed active states, dangling transitions, spawns of missing machines),
rendered to text, and edited one small mutation at a time.
"""

from __future__ import annotations

import json
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lrp

MACHINES = ("m", "n", "k")
STATES = ("a", "b", "c")
EVENTS = ("e", "f")
VARS = ("x", "y")
ACTIONS = (
    "x = x + 1", "y = 1", "1 / 0", "undefined_name", "lrp.sleep(0.01)", "pass", "x = [1, 2]",
    "x = 'text'", "None", "y = lrp.now()", "raise ValueError('no')",
    "def f():\n    return x\nf()",
)
CONDITIONS = ("True", "False", "x > 2", "1", "undefined_name", "x", "y == 1", "1 / 0")
INITIALS = ("0", "1", "x", "1 / 0", "500", "'str'", "-5", "True", "None", "10.5")

Structure = dict[str, Any]

names = st.sampled_from
blocks = st.sampled_from(ACTIONS)


@st.composite
def transitions(draw: st.DrawFn, own: tuple[str, ...] = STATES) -> Structure:
    """A transition, its states usually among `own` (the machine's)."""
    kind = draw(st.sampled_from(("on", "inline", "wildcard", "eps", "ontime")))
    trigger: object = None
    if kind == "on" or kind == "wildcard":
        trigger = draw(names(EVENTS + ("ghost",)))
    elif kind == "inline":
        trigger = draw(names(CONDITIONS))
    elif kind == "ontime":
        trigger = draw(st.one_of(st.integers(0, 300), names(VARS + ("nothing",))))
    return {
        "kind": kind, "trigger": trigger, "source": draw(names(own) | names(STATES)),
        "target": draw(names(own) | names(STATES + ("zz",))),
        "name": draw(st.none() | names(("t1", "t2"))),
    }


@st.composite
def spawns(draw: st.DrawFn) -> Structure:
    return {"machine": draw(names(MACHINES + ("ghost",))), "state": draw(names(STATES + ("zz",)))}


@st.composite
def states(draw: st.DrawFn, name: str, depth: int) -> Structure:
    entry = draw(st.lists(st.one_of(blocks, spawns()), max_size=2))
    nested: list[Structure] = []
    if depth < 2 and draw(st.integers(0, 2)) == 0:
        machine = draw(machines(draw(names(MACHINES)), depth + 1))
        nested.append(machine)
        if draw(st.integers(0, 3)) > 0:  # usually spawned, in one of its states
            start = draw(st.sampled_from(machine["states"]))["name"]
            entry.insert(draw(st.integers(0, len(entry))), {"machine": machine["name"],
                                                            "state": start})
    return {
        "name": name, "onentry": entry, "running": draw(st.none() | blocks),
        "onexit": draw(st.none() | blocks), "machines": nested,
    }


@st.composite
def machines(draw: st.DrawFn, name: str, depth: int = 0) -> Structure:
    state_names = draw(st.lists(names(STATES), min_size=1, max_size=3, unique=True))
    return {
        "name": name,
        "states": [draw(states(state, depth)) for state in state_names],
        "vars": {v: draw(names(INITIALS)) for v in draw(st.lists(names(VARS), unique=True))},
        "events": {e: draw(names(CONDITIONS))
                   for e in draw(st.lists(names(EVENTS), max_size=2, unique=True))},
        "transitions": draw(st.lists(transitions(tuple(state_names)), max_size=4)),
    }


def top_spawns(top: list[Structure]) -> st.SearchStrategy[list[Structure]]:
    """Top-level spawns, mostly of machines and states that exist."""
    existing = [{"machine": m["name"], "state": s["name"]} for m in top for s in m["states"]]
    one = st.one_of(st.sampled_from(existing), st.sampled_from(existing), spawns())
    return st.lists(one, min_size=1, max_size=3)


@st.composite
def programs(draw: st.DrawFn) -> Structure:
    machine_names = draw(st.lists(names(MACHINES), min_size=1, max_size=2, unique=True))
    top = [draw(machines(name)) for name in machine_names]
    return {
        "vars": {v: draw(names(INITIALS)) for v in draw(st.lists(names(VARS), unique=True))},
        "machines": top,
        "spawns": draw(top_spawns(top)),
    }


def block(text: str) -> str:
    return f"[{text}]" if "\n" not in text else "[\n" + text + "]"


def render_machine(machine: Structure) -> str:
    parts = [f"(machine {machine['name']}"]
    for state in machine["states"]:
        items = [f"(state {state['name']}"]
        for item in state["onentry"]:
            if isinstance(item, dict):
                items.append(f"(onentry (spawn {item['machine']} {item['state']}))")
            else:
                items.append(f"(onentry {block(item)})")
        if state["running"] is not None:
            items.append(f"(running {block(state['running'])})")
        if state["onexit"] is not None:
            items.append(f"(onexit {block(state['onexit'])})")
        items.extend(render_machine(nested) for nested in state["machines"])
        parts.append(" ".join(items) + ")")
    parts.extend(f"(var {name} := {block(init)})" for name, init in machine["vars"].items())
    parts.extend(f"(event {name} {block(cond)})" for name, cond in machine["events"].items())
    for t in machine["transitions"]:
        name = f" {t['name']}" if t["name"] else ""
        if t["kind"] == "eps":
            parts.append(f"(eps {t['source']} -> {t['target']}{name})")
        elif t["kind"] == "ontime":
            parts.append(f"(ontime {t['trigger']} {t['source']} -> {t['target']}{name})")
        elif t["kind"] == "wildcard":
            parts.append(f"(on {t['trigger']} *-> {t['target']}{name})")
        elif t["kind"] == "inline":
            parts.append(f"(on {block(t['trigger'])} {t['source']} -> {t['target']}{name})")
        else:
            parts.append(f"(on {t['trigger']} {t['source']} -> {t['target']}{name})")
    return "\n  ".join(parts) + ")"


def render(program: Structure) -> str:
    parts = [f"(var {name} := {block(init)})" for name, init in program["vars"].items()]
    parts.extend(render_machine(machine) for machine in program["machines"])
    parts.extend(f"(spawn {s['machine']} {s['state']})" for s in program["spawns"])
    return "\n".join(parts)


def all_machines(program: Structure) -> list[Structure]:
    found: list[Structure] = []

    def visit(machine: Structure) -> None:
        found.append(machine)
        for state in machine["states"]:
            for nested in state["machines"]:
                visit(nested)

    for machine in program["machines"]:
        visit(machine)
    return found


def mutate(data: st.DataObject, program: Structure) -> None:
    """One small edit of the kind a programmer makes while the program runs."""
    machine = data.draw(st.sampled_from(all_machines(program)))
    state = data.draw(st.sampled_from(machine["states"]))
    choice = data.draw(st.integers(0, 11))
    if choice == 0:
        missing = [s for s in STATES if s not in {x["name"] for x in machine["states"]}]
        if missing:
            machine["states"].append(data.draw(states(data.draw(names(missing)), 2)))
    elif choice == 1 and len(machine["states"]) > 1:
        machine["states"].remove(state)
    elif choice == 2:
        state["running"] = data.draw(st.none() | blocks)
    elif choice == 3:
        state["onexit"] = data.draw(st.none() | blocks)
    elif choice == 4:
        state["onentry"] = data.draw(st.lists(st.one_of(blocks, spawns()), max_size=2))
    elif choice == 5:
        own = tuple(x["name"] for x in machine["states"])
        machine["transitions"].append(data.draw(transitions(own)))
    elif choice == 6 and machine["transitions"]:
        machine["transitions"].pop(data.draw(st.integers(0, len(machine["transitions"]) - 1)))
    elif choice == 7:
        scope = data.draw(st.sampled_from((machine["vars"], program["vars"])))
        scope[data.draw(names(VARS))] = data.draw(names(INITIALS))
    elif choice == 8:
        scope = data.draw(st.sampled_from((machine["vars"], program["vars"])))
        scope.pop(data.draw(names(VARS)), None)
    elif choice == 9:
        machine["events"][data.draw(names(EVENTS))] = data.draw(names(CONDITIONS))
    elif choice == 10:
        program["spawns"] = data.draw(top_spawns(program["machines"]))
    elif not state["machines"]:
        state["machines"].append(data.draw(machines(data.draw(names(MACHINES)), 2)))


def check_invariants(it: lrp.Interpreter) -> None:
    """Every live instance has exactly one active state, which exists in the current program."""
    machines_by_path = {machine.path: machine for machine in it.program.all_machines()}
    paths = [instance.path for instance in it.instances()]
    assert len(paths) == len(set(paths))
    for instance in it.instances():
        machine = machines_by_path.get(instance.machine.path)
        assert machine is not None, f"{instance.path} runs a machine the program lacks"
        assert instance.machine is machine
        assert sum(state is instance.state for state in machine.states) == 1
    assert len(it.active_states()) == len(paths)


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(initial=programs(), data=st.data())
def test_random_programs_under_random_live_edits_keep_every_instance_in_one_existing_state(
    initial: Structure, data: st.DataObject
) -> None:
    clock = lrp.ManualClock()
    it = lrp.Interpreter(render(initial), clock=clock)
    check_invariants(it)
    program = initial
    for _ in range(data.draw(st.integers(1, 8))):
        action = data.draw(st.sampled_from(("edit", "edit", "step", "step", "time", "pause",
                                            "restart", "broken")))
        if action == "edit":
            mutate(data, program)
            result = it.update(render(program))
            assert result.applied, result.error
        elif action == "broken":
            assert not it.update(render(program) + "\n(machine").applied
        elif action == "time":
            clock.advance(data.draw(st.integers(0, 400)))
        elif action == "pause":
            if it.paused:
                it.resume()
            else:
                it.pause()
        elif action == "restart":
            it.restart()
        for _ in range(data.draw(st.integers(1, 3))):
            it.step()
            check_invariants(it)
    json.dumps(it.snapshot(), allow_nan=False)
