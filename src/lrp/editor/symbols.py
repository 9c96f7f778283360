"""Every name of a program and every place that names it: the index the language server
answers definition, references, rename, hover and symbols from.

Names resolve lexically, as the interpreter resolves them: a transition's states in its
machine, its event and ``ontime`` variable in its machine and the machines around it (then the
globals), a spawn's machine among the machines nested in the spawning state, the enclosing
states and the top level, its start state in that machine. Variable names used inside Python
blocks are found with `ast` and count as references of the variable in scope.
"""

from __future__ import annotations

import ast
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Literal

from ..language.blocks import dedent_block
from ..language.errors import Span
from ..language.syntax import Block, Machine, Program, Spawn, State, Var

Kind = Literal["machine", "state", "event", "var"]


@dataclass(frozen=True, slots=True)
class Symbol:
    """A declared name: `key` identifies it (``state:follower/moving``), `container` is the
    path of the machine it belongs to (empty for globals and top-level machines)."""

    key: str
    kind: Kind
    name: str
    span: Span
    container: str
    filename: str
    detail: str = ""


@dataclass(frozen=True, slots=True)
class Occurrence:
    """A place in the text naming symbol `key` (its declaration when `declaration`)."""

    key: str
    span: Span
    declaration: bool


@dataclass(slots=True)
class Index:
    """The symbols of one program and their occurrences, ordered by position."""

    program: Program
    symbols: dict[str, Symbol] = field(default_factory=dict)
    occurrences: list[Occurrence] = field(default_factory=list)
    _own: list[Occurrence] = field(default_factory=list)  # in the program's own file
    _starts: list[tuple[int, int]] = field(default_factory=list)

    def at(self, line: int, column: int) -> Occurrence | None:
        """The occurrence in the program's own file covering 1-based `line`, `column` (also
        just after its end)."""
        index = bisect_right(self._starts, (line, column)) - 1
        for candidate in self._own[max(index - 1, 0): index + 1][::-1]:
            span = candidate.span
            if span.line == line and span.column <= column <= span.end_column:
                return candidate
        return None

    def references(self, key: str) -> list[Occurrence]:
        return [o for o in self.occurrences if o.key == key]

    def machine(self, path: str) -> Machine | None:
        return next((m for m in self.program.all_machines() if m.path == path), None)


def index(program: Program) -> Index:
    """The index of `program`."""
    found = Index(program)
    _Indexer(program, found).run()
    found.occurrences.sort(key=lambda o: (o.span.file or "", o.span.line, o.span.column))
    found._own = [o for o in found.occurrences if o.span.file is None]
    found._starts = [(o.span.line, o.span.column) for o in found._own]
    return found


def state_key(machine: Machine, name: str) -> str:
    return f"state:{machine.path}/{name}"


@dataclass(slots=True)
class _Scope:
    """What a machine sees: itself and the machines around it (innermost first), and the
    machines a spawn in each of its states may name."""

    chain: list[Machine]
    spawnable: list[dict[str, Machine]]


class _Indexer:
    def __init__(self, program: Program, found: Index) -> None:
        self.program = program
        self.found = found
        self.filename = program.filename

    def declare(self, key: str, kind: Kind, name: str, span: Span | None, container: str,
                detail: str = "") -> None:
        if span is None or key in self.found.symbols:
            return
        self.found.symbols[key] = Symbol(key, kind, name, span, container,
                                         self.program.file_of(span), detail)
        self.found.occurrences.append(Occurrence(key, span, True))

    def refer(self, key: str | None, span: Span | None) -> None:
        if key is not None and span is not None and key in self.found.symbols:
            self.found.occurrences.append(Occurrence(key, span, False))

    def run(self) -> None:
        for var in self.program.variables:
            self.declare(f"var::{var.name}", "var", var.name, var.name_span, "", _init(var))
        for machine in self.program.all_machines():
            self._declare_machine(machine)
        top = {m.name: m for m in self.program.machines}
        for spawn in self.program.spawns:
            self._spawn(spawn, [top])
        for var in self.program.variables:
            self._block(var.init, [], [])
        for machine in self.program.machines:
            self._machine(machine, _Scope([], [top]))

    def _declare_machine(self, machine: Machine) -> None:
        container = machine.path.rpartition("/")[0].rpartition("/")[0]
        self.declare(f"machine:{machine.path}", "machine", machine.name, machine.name_span,
                     container, machine.path)
        for state in machine.states:
            self.declare(state_key(machine, state.name), "state", state.name, state.name_span,
                         machine.path)
        for event in machine.events:
            self.declare(f"event:{machine.path}:{event.name}", "event", event.name,
                         event.name_span, machine.path, f"[{event.block.text}]")
        for var in machine.variables:
            self.declare(f"var:{machine.path}:{var.name}", "var", var.name, var.name_span,
                         machine.path, _init(var))

    def _machine(self, machine: Machine, outer: _Scope) -> None:
        scope = _Scope([machine, *outer.chain], outer.spawnable)
        for transition in machine.transitions:
            if transition.source is not None:
                self.refer(state_key(machine, transition.source), transition.source_span)
            self.refer(state_key(machine, transition.target), transition.target_span)
            trigger = transition.trigger
            if isinstance(trigger, Block):
                self._block(trigger, scope.chain, [])
            elif isinstance(trigger, str) and transition.kind in ("on", "wildcard"):
                self.refer(self._event(scope.chain, trigger), transition.trigger_span)
            elif isinstance(trigger, str) and transition.kind == "ontime":
                self.refer(self._var(scope.chain, trigger, []), transition.trigger_span)
        for event in machine.events:
            self._block(event.block, scope.chain, [])
        for var in machine.variables:
            self._block(var.init, scope.chain, [])
        for state in machine.states:
            self._state(machine, state, scope)

    def _state(self, machine: Machine, state: State, scope: _Scope) -> None:
        spawnable = [{m.name: m for m in state.machines}, *scope.spawnable]
        for item in state.onentry:
            if isinstance(item, Spawn):
                self._spawn(item, spawnable)
            else:
                self._block(item, scope.chain, [])
        for block in (state.running, state.onexit):
            if block is not None:
                self._block(block, scope.chain, [])
        for nested in state.machines:
            self._machine(nested, _Scope(scope.chain, spawnable))

    def _spawn(self, spawn: Spawn, spawnable: list[dict[str, Machine]]) -> None:
        target = next((s[spawn.machine] for s in spawnable if spawn.machine in s), None)
        if target is None:
            return
        self.refer(f"machine:{target.path}", spawn.machine_span)
        self.refer(state_key(target, spawn.state), spawn.state_span)

    def _event(self, chain: list[Machine], name: str) -> str | None:
        for machine in chain:
            if machine.event(name) is not None:
                return f"event:{machine.path}:{name}"
        return None

    def _var(self, chain: list[Machine], name: str, local: list[str]) -> str | None:
        if name in local:
            return None
        for machine in chain:
            if any(v.name == name for v in machine.variables):
                return f"var:{machine.path}:{name}"
        if any(v.name == name for v in self.program.variables):
            return f"var::{name}"
        return None

    def _block(self, block: Block, chain: list[Machine], local: list[str]) -> None:
        for name, span in block_names(block):
            self.refer(self._var(chain, name, local), span)


def _init(var: Var) -> str:
    return f"[{var.init.text}]"


def block_names(block: Block) -> list[tuple[str, Span]]:
    """The plain names a block's Python reads or binds, with their spans in the file
    (attribute names, keyword arguments and names inside nested functions' parameters are
    not plain names)."""
    text, removed = dedent_block(block.source, block.span.column)
    try:
        tree = ast.parse(text)
    except (SyntaxError, ValueError):
        return []
    lines = text.split("\n")
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            row = node.lineno - 1
            raw = lines[row].encode()
            column = len(raw[: node.col_offset].decode(errors="replace"))
            line = block.span.line + row
            start = removed + column + 1
            found.append((node.id, Span(line, start, line, start + len(node.id))))
    return found
