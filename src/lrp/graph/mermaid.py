"""Mermaid flowchart text of a program's machines, for Markdown (GitHub, GitLab, MkDocs).

A flowchart rather than a state diagram: Mermaid's state diagrams cannot label composite
states freely nor draw the spawn of a machine from a state in another composite. Machines are
subgraphs, nested machines sit in a subgraph of the state that holds them.
"""

from __future__ import annotations

import os

from ..language.syntax import Machine, Program, State
from .facts import Facts, facts, has_nested, trigger_label

CLASSES = """  classDef state fill:#ffffff,stroke:#2b2b2b,color:#2b2b2b
  classDef start fill:#2b2b2b,stroke:#2b2b2b,color:#2b2b2b
  classDef spawned stroke-width:3px
  classDef unreachable fill:#f4f4f4,stroke:#9a9a9a,color:#9a9a9a,stroke-dasharray:4 3
  classDef events fill:#fbfbf4,stroke:#b8b8a0,color:#555555
  classDef any fill:none,stroke:none,color:#555555
"""


def text(label: str) -> str:
    """A quoted Mermaid label: quotes, angle brackets and ``#`` as entities."""
    escaped = (label.replace("#", "#35;").replace('"', "#quot;")
               .replace("<", "#lt;").replace(">", "#gt;"))
    return f'"{escaped}"'


class _Ids:
    """Short identifiers for Mermaid (names may hold characters its grammar reserves)."""

    def __init__(self) -> None:
        self.known: dict[str, str] = {}

    def __call__(self, prefix: str, key: str) -> str:
        full = f"{prefix}:{key}"
        if full not in self.known:
            self.known[full] = f"{prefix}{len(self.known)}"
        return self.known[full]


def to_mermaid(program: Program, machine: str | None = None) -> str:
    """The Mermaid text of `program` (or of one machine and what is nested in it)."""
    found = facts(program, machine)
    ids = _Ids()
    out = ["flowchart LR\n"]
    edges: list[str] = []
    classes: dict[str, list[str]] = {}
    for root in found.roots:
        _machine(found, root, ids, out, edges, classes, "  ")
    out.extend(edges)
    out.append(CLASSES)
    for name, members in classes.items():
        out.append(f"  class {','.join(members)} {name}\n")
    return "".join(out)


def _machine(found: Facts, machine: Machine, ids: _Ids, out: list[str], edges: list[str],
             classes: dict[str, list[str]], pad: str) -> None:
    title = machine.name
    if machine.span.file is not None:  # from an imported module
        title += f" ({os.path.basename(machine.span.file)})"
    if machine.path in found.unspawned:
        title += " (never spawned)"
    out.append(f"{pad}subgraph {ids('m', machine.path)} [{text(title)}]\n")
    inner = pad + "  "
    out.append(f"{inner}direction LR\n")
    for mark in found.starts(machine):
        start = ids("p", f"{machine.path}/{mark.state}")
        out.append(f'{inner}{start}((" "))\n')
        classes.setdefault("start", []).append(start)
        edges.append(f"  {start} --> {ids('s', f'{machine.path}/{mark.state}')}\n")
    for state in machine.states:
        _state(found, machine, state, ids, out, edges, classes, inner)
    if any(t.kind == "wildcard" for t in machine.transitions):
        anywhere = ids("a", machine.path)
        out.append(f"{inner}{anywhere}[{text('* (any state)')}]\n")
        classes.setdefault("any", []).append(anywhere)
    if machine.events:
        shown = ", ".join(
            e.name + (" (unused)" if (machine.path, e.name) in found.unused_events else "")
            for e in machine.events
        )
        note = ids("e", machine.path)
        out.append(f"{inner}{note}[{text('events: ' + shown)}]\n")
        classes.setdefault("events", []).append(note)
    for transition in machine.transitions:
        if transition.kind == "wildcard":
            source = ids("a", machine.path)
        elif machine.state(transition.source or "") is not None:
            source = ids("s", f"{machine.path}/{transition.source}")
        else:
            continue  # a missing source state: the checker reports it
        target = ids("s", f"{machine.path}/{transition.target}")
        if machine.state(transition.target) is None:
            out.append(f"{inner}{target}[{text(transition.target + ' (missing)')}]\n")
        arrow = "-.->" if transition.kind == "eps" else "-->"
        edges.append(f"  {source} {arrow}|{text(trigger_label(transition))}| {target}\n")
    out.append(f"{pad}end\n")


def _state(found: Facts, machine: Machine, state: State, ids: _Ids, out: list[str],
           edges: list[str], classes: dict[str, list[str]], pad: str) -> None:
    node = ids("s", f"{machine.path}/{state.name}")
    grey = (machine.path, state.name) in found.unreachable or machine.path in found.unspawned
    classes.setdefault("unreachable" if grey else "state", []).append(node)
    if state.name in {m.state for m in found.starts(machine)}:
        classes.setdefault("spawned", []).append(node)
    drawn = {m.path: m for m in found.drawn()}
    for mark in found.spawns:
        if mark.owner == (machine.path, state.name) and mark.machine in drawn:
            start = ids("p", f"{mark.machine}/{mark.state}")
            edges.append(f"  {node} -.->|{text('spawn')}| {start}\n")
    if not has_nested(state):
        out.append(f"{pad}{node}({text(state.name)})\n")
        return
    out.append(f'{pad}subgraph {ids("h", f"{machine.path}/{state.name}")} [" "]\n')
    inner = pad + "  "
    out.append(f"{inner}direction LR\n")
    out.append(f"{inner}{node}({text(state.name)})\n")
    for nested in state.machines:
        _machine(found, nested, ids, out, edges, classes, inner)
    out.append(f"{pad}end\n")
