"""Static checks: the golden table of broken snippets, lexical scoping, and agreement with the
interpreter about what does not resolve."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lrp
from lrp.language.check import check

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.lrp"))
UNREACHABLE = "no spawn of '{}' starts in it and no transition from a reachable state leads to it"
UNUSED = "no transition of this machine or of a machine nested in it uses it"


def diagnose(text: str) -> list[tuple[str, str | None]]:
    program = lrp.parse(text.lstrip("\n"), "t.lrp")
    return [(d.headline(), d.hint) for d in check(program)]


GOLDEN = [
    ("transition to a missing state", """
(machine stopwatch
  (state tick) (state tock) (state waiting)
  (ontime 500 tick -> tok t_tito)
  (ontime 500 tock -> tick)
  (on [True] waiting -> tick))
(spawn stopwatch waiting)
""", [
        ("t.lrp:3:23: error: unknown state 'tok' in transition 't_tito'",
         "machine 'stopwatch' has states: tick, tock, waiting (did you mean 'tock'?)"),
    ]),
    ("transition from a missing state", """
(machine m
  (state a) (state b)
  (eps a -> b)
  (eps bb -> a back))
(spawn m a)
""", [
        ("t.lrp:4:8: error: unknown source state 'bb' in transition 'back'",
         "machine 'm' has states: a, b (did you mean 'b'?)"),
    ]),
    ("transition on a missing event", """
(machine m
  (state a) (state b)
  (event go [True])
  (on og a -> b t-go))
(spawn m a)
""", [
        ("t.lrp:3:10: warning: unused event 'go' in machine 'm'", UNUSED),
        ("t.lrp:4:7: error: unknown event 'og' in transition 't-go'", "events in scope: go"),
    ]),
    ("a misspelt name counts as its suggestion for the warnings: one typo, one diagnostic", """
(machine m
  (state idle) (state moving)
  (event started [True])
  (on startd idle -> movin))
(spawn m idle)
""", [
        ("t.lrp:4:7: error: unknown event 'startd' in transition 'idle->movin'",
         "events in scope: started (did you mean 'started'?)"),
        ("t.lrp:4:22: error: unknown state 'movin' in transition 'idle->movin'",
         "machine 'm' has states: idle, moving (did you mean 'moving'?)"),
    ]),
    ("an event of a nested machine is not in scope outside it", """
(machine outer
  (state s
    (machine inner (state x) (event ready [True]))
    (onentry (spawn inner x)))
  (state t)
  (on ready s -> t))
(spawn outer s)
""", [
        ("t.lrp:3:37: warning: unused event 'ready' in machine 'inner'", UNUSED),
        ("t.lrp:6:7: error: unknown event 'ready' in transition 's->t'",
         "event 'ready' is declared in machine 'outer/s/inner', out of scope here: a machine "
         "sees its own events and those of the machines around it"),
    ]),
    ("ontime naming a missing variable", """
(var delay := [500])
(machine m
  (state a) (state b)
  (ontime dealy a -> b)
  (ontime delay b -> a))
(spawn m a)
""", [
        ("t.lrp:4:11: error: unknown variable 'dealy' in the timeout of transition 'a->b'",
         "variables in scope: delay (did you mean 'delay'?)"),
    ]),
    ("ontime naming a variable of a nested machine", """
(machine outer
  (state s (machine inner (var wait := [10]) (state x)) (onentry (spawn inner x)))
  (state t)
  (ontime wait s -> t))
(spawn outer s)
""", [
        ("t.lrp:4:11: error: unknown variable 'wait' in the timeout of transition 's->t'",
         "variable 'wait' is declared in machine 'outer/s/inner', out of scope here: a "
         "machine sees its own variables, those of the machines around it and the globals"),
    ]),
    ("spawn of a missing machine", """
(machine follower (state go))
(spawn folower go)
""", [
        ("t.lrp:2:8: error: spawn of unknown machine 'folower'",
         "machines in scope: follower (did you mean 'follower'?)"),
    ]),
    ("spawn of a nested machine from top level", """
(machine follower
  (state looking (machine lookalgo (state left)) (onentry (spawn lookalgo left))))
(spawn follower looking)
(spawn lookalgo left)
""", [
        ("t.lrp:4:8: error: spawn of unknown machine 'lookalgo'",
         "machine 'lookalgo' is declared in state 'follower/looking' and can only be "
         "spawned from there or from states nested in it"),
    ]),
    ("spawn in a missing start state", """
(machine follower (state moving) (state looking) (eps looking -> moving))
(spawn follower lookin)
""", [
        ("t.lrp:2:17: error: spawn of machine 'follower' in unknown state 'lookin'",
         "machine 'follower' has states: moving, looking (did you mean 'looking'?)"),
    ]),
    ("onentry spawn in a missing start state", """
(machine m
  (state a (machine sub (state x)) (onentry (spawn sub y))))
(spawn m a)
""", [
        ("t.lrp:2:56: error: spawn of machine 'sub' in unknown state 'y'",
         "machine 'sub' has states: x"),
    ]),
    ("unreachable states, also those reached only from unreachable ones", """
(machine m
  (state a) (state b) (state lost) (state also-lost)
  (eps a -> b)
  (eps lost -> also-lost))
(spawn m a)
""", [
        ("t.lrp:2:30: warning: unreachable state 'lost' in machine 'm'",
         UNREACHABLE.format("m")),
        ("t.lrp:2:43: warning: unreachable state 'also-lost' in machine 'm'",
         UNREACHABLE.format("m")),
    ]),
    ("a top-level machine never spawned", """
(machine main (state idle))
(machine helper (state x))
(spawn main idle)
""", [
        ("t.lrp:2:10: warning: machine 'helper' is never spawned",
         "start it with (spawn helper x) at top level or in an onentry"),
    ]),
    ("a nested machine never spawned", """
(machine m (state a (machine sub (state x))))
(spawn m a)
""", [
        ("t.lrp:1:30: warning: machine 'sub' is never spawned",
         "start it from state 'a': (onentry (spawn sub x))"),
    ]),
    ("an unused event", """
(machine m
  (state a) (state b)
  (event used [True])
  (event spare [False])
  (on used a -> b))
(spawn m a)
""", [
        ("t.lrp:4:10: warning: unused event 'spare' in machine 'm'", UNUSED),
    ]),
    ("a second top-level spawn of one machine", """
(machine m (state a) (state b) (eps a -> b))
(spawn m a)
(spawn m b)
""", [
        ("t.lrp:3:1: warning: machine 'm' is already spawned at top level (at 2:1); "
         "this spawn is ignored", None),
    ]),
]


@pytest.mark.parametrize(("text", "expected"), [(t, e) for _, t, e in GOLDEN],
                         ids=[name for name, _, _ in GOLDEN])
def test_golden_diagnostics(text, expected):
    assert diagnose(text) == expected


def test_diagnostic_renders_position_excerpt_caret_and_hint():
    text = "(machine stopwatch\n  (state tick) (state tock)\n  (ontime 500 tick -> tok t_tito)" \
           "\n  (eps tick -> tock) (eps tock -> tick))\n(spawn stopwatch tick)\n"
    [diagnostic] = check(lrp.parse(text, "follower.lrp"))
    assert str(diagnostic) == (
        "follower.lrp:3:23: error: unknown state 'tok' in transition 't_tito'\n"
        "      (ontime 500 tick -> tok t_tito)\n"
        "                          ^^^\n"
        "  machine 'stopwatch' has states: tick, tock (did you mean 'tock'?)"
    )


def test_events_and_variables_resolve_in_the_machine_and_the_machines_around_it():
    text = """
(var globaldelay := [5])
(machine outer
  (var outerdelay := [10])
  (event go [True])
  (state s
    (machine inner
      (state a) (state b) (state c)
      (on go a -> b)
      (ontime outerdelay b -> c)
      (ontime globaldelay c -> a))
    (onentry (spawn inner a))))
(spawn outer s)
"""
    assert diagnose(text) == []


def test_spawns_resolve_to_the_state_s_machines_then_enclosing_states_then_top_level():
    text = """
(machine helper (state h))
(machine main
  (state s
    (machine child
      (state c (onentry (spawn sibling x)) (onentry (spawn helper h))))
    (machine sibling (state x))
    (onentry (spawn child c))))
(spawn main s)
"""
    assert diagnose(text) == []


def test_wildcard_transitions_reach_their_target():
    text = """
(machine m (state a) (state panic) (event alarm [False]) (on alarm *-> panic))
(spawn m a)
"""
    assert diagnose(text) == []


def test_a_machine_spawned_only_from_an_unreachable_state_is_reported_through_that_state():
    text = """
(machine m
  (state a)
  (state lost (machine sub (state x) (state y) (eps x -> y)) (onentry (spawn sub x))))
(spawn m a)
"""
    assert diagnose(text) == [
        ("t.lrp:3:10: warning: unreachable state 'lost' in machine 'm'", UNREACHABLE.format("m")),
    ]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda path: path.name)
def test_examples_have_no_static_problems(path):
    assert check(lrp.parse(path.read_text(), path.name)) == []


def test_line_follower_has_no_static_problems():
    path = next(p for p in EXAMPLES if p.name == "line_follower.lrp")
    assert check(lrp.parse(path.read_text(), path.name)) == []


# The interpreter notices a problem only where it looks (a transition from the active state,
# its target before its trigger), so compare on the snippets with one such error.
RESOLUTION_ERRORS = [
    (name, text) for name, text, expected in GOLDEN
    if [": error: " in headline and "source state" not in headline
        for headline, _ in expected].count(True) == 1
]


@pytest.mark.parametrize("text", [text for _, text in RESOLUTION_ERRORS],
                         ids=[name for name, _ in RESOLUTION_ERRORS])
def test_every_unresolved_name_is_one_the_interpreter_also_reports_at_the_same_place(text):
    program = lrp.parse(text.lstrip("\n"), "t.lrp")
    errors = {(d.line, d.column) for d in check(program) if d.severity == "error"}
    clock = lrp.ManualClock()
    interpreter = lrp.Interpreter(program, clock=clock)
    for _ in range(5):
        interpreter.step()
        clock.advance(1000)
    notified = {(n.line, n.column) for n in interpreter.notifications}
    assert errors and errors <= notified


NAMES = st.sampled_from(["a", "b", "c", "m", "n", "go", "t"])


@st.composite
def programs(draw: st.DrawFn) -> str:
    """Texts of random small programs with unique names per scope, so they parse."""
    def machine(name: str, depth: int) -> str:
        states = draw(st.lists(NAMES, unique=True, max_size=3))
        events = draw(st.lists(NAMES, unique=True, max_size=2))
        parts = []
        for state in states:
            inner = ""
            if depth < 2 and draw(st.booleans()):
                inner = machine(draw(NAMES), depth + 1)
                inner += f" (onentry (spawn {draw(NAMES)} {draw(NAMES)}))"
            parts.append(f"(state {state} {inner})")
        parts += [f"(event {event} [True])" for event in events]
        for _ in range(draw(st.integers(0, 3))):
            kind = draw(st.sampled_from(["on", "eps", "ontime", "wildcard"]))
            source, target, trigger = draw(NAMES), draw(NAMES), draw(NAMES)
            parts.append({
                "on": f"(on {trigger} {source} -> {target})",
                "eps": f"(eps {source} -> {target})",
                "ontime": f"(ontime {trigger} {source} -> {target})",
                "wildcard": f"(on {trigger} *-> {target})",
            }[kind])
        if draw(st.booleans()):
            parts.append(f"(var {draw(NAMES)} := [1])")
        return f"(machine {name} {' '.join(parts)})"

    tops = draw(st.lists(NAMES, unique=True, min_size=1, max_size=2))
    spawns = [f"(spawn {draw(NAMES)} {draw(NAMES)})" for _ in range(draw(st.integers(0, 2)))]
    return "\n".join([machine(name, 0) for name in tops] + spawns)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(programs())
def test_check_never_raises_and_points_into_the_text_in_order(text):
    try:
        program = lrp.parse(text, "p.lrp")
    except lrp.LRPSyntaxError:
        return  # a var named like a state is fine, but e.g. duplicate machine names are not
    diagnostics = check(program)
    lines = text.splitlines()
    for diagnostic in diagnostics:
        assert diagnostic.severity in ("error", "warning")
        assert 1 <= diagnostic.line <= len(lines)
        assert 1 <= diagnostic.column <= len(lines[diagnostic.line - 1])
    positions = [(d.line, d.column) for d in diagnostics]
    assert positions == sorted(positions)
