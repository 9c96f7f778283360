"""Graphviz DOT text of a program's machines: one cluster per machine, nested machines as
clusters inside the state that holds them, spawns marked, checker findings greyed."""

from __future__ import annotations

import os

from ..language.syntax import Machine, Program, State
from .facts import Facts, facts, has_nested, trigger_label

GREY = "#9a9a9a"
INK = "#2b2b2b"
MACHINE_COLOR = "#5b7ba6"
HOLDER_FILL = "#eef3f9"

HEADER = f"""digraph lrp {{
  graph [rankdir=LR, compound=true, fontname="Helvetica", fontsize=12, nodesep=0.3,
         ranksep=0.45, labeljust=l, pad=0.2, newrank=true];
  node [shape=box, style="rounded,filled", fillcolor="#ffffff", color="{INK}",
        fontname="Helvetica", fontsize=11, height=0.35, margin="0.12,0.05"];
  edge [fontname="Helvetica", fontsize=9, color="#555555", arrowsize=0.7];
"""


def quote(text: str) -> str:
    """A DOT quoted string (backslashes and quotes escaped, so labels show literally)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def html(text: str) -> str:
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


def state_id(machine: Machine, state: str) -> str:
    return quote(f"state:{machine.path}/{state}")


def start_id(machine: Machine, state: str) -> str:
    return quote(f"start:{machine.path}/{state}")


def to_dot(program: Program, machine: str | None = None) -> str:
    """The DOT text of `program` (or of one machine and what is nested in it)."""
    found = facts(program, machine)
    out = [HEADER]
    edges: list[str] = []
    for root in found.roots:
        _machine(found, root, out, edges, "  ")
    out.extend(edges)
    out.append("}\n")
    return "".join(out)


def _machine(found: Facts, machine: Machine, out: list[str], edges: list[str],
             pad: str) -> None:
    never = machine.path in found.unspawned
    color = GREY if never else MACHINE_COLOR
    title = f"<b>{html(machine.name)}</b>"
    if machine.span.file is not None:  # from an imported module
        title += f' <font color="#7f8c9b">({html(os.path.basename(machine.span.file))})</font>'
    if never:
        title += ' <font color="#9a9a9a">(never spawned)</font>'
    out.append(f"{pad}subgraph {quote('cluster:' + machine.path)} {{\n")
    inner = pad + "  "
    out.append(f'{inner}label=<{title}>; style="rounded,dashed"; color="{color}"; '
               f'fontcolor="{color}"; margin=10;\n')
    for mark in found.starts(machine):
        out.append(f'{inner}{start_id(machine, mark.state)} [shape=point, width=0.14, '
                   f'style=filled, fillcolor="{INK}", label=""];\n')
        edges.append(f"  {start_id(machine, mark.state)} -> {state_id(machine, mark.state)} "
                     "[arrowsize=0.6];\n")
    for state in machine.states:
        _state(found, machine, state, out, edges, inner)
    if any(t.kind == "wildcard" for t in machine.transitions):
        out.append(f'{inner}{quote("any:" + machine.path)} [shape=plaintext, style="", '
                   f'label="* (any state)", fontcolor="#555555"];\n')
    if machine.events:
        shown = ", ".join(
            f'<font color="{GREY}">{html(e.name)} (unused)</font>'
            if (machine.path, e.name) in found.unused_events else html(e.name)
            for e in machine.events
        )
        out.append(f'{inner}{quote("events:" + machine.path)} [shape=note, style="filled", '
                   f'fillcolor="#fbfbf4", color="#b8b8a0", fontsize=9, '
                   f'label=<events: {shown}>];\n')
    for transition in machine.transitions:
        label = quote(trigger_label(transition))
        tip = quote(transition.label())
        style = ', style=dashed' if transition.kind == "eps" else ""
        if transition.kind == "wildcard":
            source = quote("any:" + machine.path)
        elif machine.state(transition.source or "") is not None:
            source = state_id(machine, transition.source or "")
        else:
            continue  # a missing source state: the checker reports it, nothing to draw from
        target = state_id(machine, transition.target)
        if machine.state(transition.target) is None:
            target = _missing(machine, transition.target, out, inner)
        edges.append(f"  {source} -> {target} [label={label}, tooltip={tip}{style}];\n")
    out.append(f"{pad}}}\n")


def _state(found: Facts, machine: Machine, state: State, out: list[str], edges: list[str],
           pad: str) -> None:
    grey = (machine.path, state.name) in found.unreachable or machine.path in found.unspawned
    look = (f', color="{GREY}", fontcolor="{GREY}", fillcolor="#f4f4f4", '
            'style="rounded,filled,dashed"') if grey else ""
    starts = {m.state for m in found.starts(machine)}
    bold = ", penwidth=2" if state.name in starts else ""
    node = f"{pad}{state_id(machine, state.name)} [label={quote(state.name)}{look}{bold}];\n"
    drawn = {m.path: m for m in found.drawn()}
    for mark in found.spawns:
        if mark.owner == (machine.path, state.name) and mark.machine in drawn:
            edges.append(
                f"  {state_id(machine, state.name)} -> {start_id(drawn[mark.machine], mark.state)}"
                ' [style=dotted, label="spawn", arrowhead=open];\n'
            )
    if not has_nested(state):
        out.append(node)
        return
    out.append(f"{pad}subgraph {quote('cluster:holder:' + machine.path + '/' + state.name)} {{\n")
    inner = pad + "  "
    out.append(f'{inner}label=""; style="rounded,filled"; fillcolor="{HOLDER_FILL}"; '
               f'color="#c5d3e6"; margin=8;\n')
    out.append("  " + node)
    for nested in state.machines:
        _machine(found, nested, out, edges, inner)
    out.append(f"{pad}}}\n")


def _missing(machine: Machine, name: str, out: list[str], pad: str) -> str:
    """A transition to a state that does not exist is drawn to a red placeholder."""
    node = quote(f"missing:{machine.path}/{name}")
    out.append(f'{pad}{node} [label={quote(name + " (missing)")}, color="#c0392b", '
               'fontcolor="#c0392b", style="rounded,dashed"];\n')
    return node
