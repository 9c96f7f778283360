"""The program as a frozen value: the tree the parser builds and the interpreter reads.

Nodes are frozen, slotted dataclasses that never change once parsed. Positions (`Span`) are
excluded from equality, so two parses of texts that differ only in layout compare equal.
Machines carry their lexical path (``follower/looking/lookalgo``), the stable key the runtime
uses for everything it keeps about them. A node that a re-parse moved to other lines
computes its positions when they are first read (`positions`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from types import CodeType
from typing import Literal

from .errors import Span
from .positions import Positioned, memo, memos, origin, shift_code_lines

TransitionKind = Literal["on", "wildcard", "eps", "ontime"]


@dataclass(frozen=True, slots=True)
class Code:
    """A block compiled for execution: statements, then an optional final expression.

    `column_offset` is what dedenting removed, to map a column in the compiled text back to
    its column in the `.lrp` file; `normalized` is the dedented text without trailing blanks,
    what Python sees, used to compare two versions of a block. `assigns` holds the names the
    block can bind in its namespace (None: it may bind any, e.g. through ``globals()``).
    `warnings` are the compile warnings Python gave (``invalid decimal literal``), each at its
    1-based line in the block and 0-based column in the dedented text (see `block_warnings`).
    """

    body: CodeType | None
    tail: CodeType | None
    column_offset: int
    normalized: str
    assigns: frozenset[str] | None = None
    warnings: tuple[tuple[str, int, int], ...] = ()  # Python's: (message, line, column)

    def moved(self, lines: int) -> Code:
        """The code with its line numbers moved by `lines` (a block that moved)."""
        return Code(
            shift_code_lines(self.body, lines) if self.body is not None else None,
            shift_code_lines(self.tail, lines) if self.tail is not None else None,
            self.column_offset, self.normalized, self.assigns, self.warnings,
        )


@dataclass(frozen=True, slots=True)
class Block(Positioned):
    """Python source between ``[`` and ``]``; its value is that of its last expression."""

    source: str
    span: Span = field(compare=False)
    code: Code = field(compare=False, repr=False)

    @property
    def text(self) -> str:
        """The dedented source, as Python sees it: used for display and comparison."""
        code: Code = origin(self).code  # a moved block's code is moved when first read
        return code.normalized


@dataclass(frozen=True, slots=True)
class Var(Positioned):
    """``(var NAME := [init])``: a global, or a variable of each instance of its machine."""

    name: str
    init: Block
    span: Span = field(compare=False)
    name_span: Span | None = field(compare=False, default=None)


@dataclass(frozen=True, slots=True)
class Event(Positioned):
    """``(event NAME [condition])``: occurs when the condition is a boolean true."""

    name: str
    block: Block
    span: Span = field(compare=False)
    name_span: Span | None = field(compare=False, default=None)


@dataclass(frozen=True, slots=True)
class Spawn(Positioned):
    """``(spawn MACHINE STATE)``: start an instance of a machine in a start state."""

    machine: str
    state: str
    span: Span = field(compare=False)
    machine_span: Span = field(compare=False)
    state_span: Span = field(compare=False)


@dataclass(frozen=True, slots=True)
class Transition(Positioned):
    """A transition of a machine.

    `kind` is ``on`` (an event, named or an inline block), ``wildcard`` (``*->``, from every
    state), ``eps`` (fires right after entry) or ``ontime`` (after a timeout in ms, a literal
    or a variable name). `source` is None for wildcards.
    """

    kind: TransitionKind
    trigger: str | int | Block | None
    source: str | None
    target: str
    name: str | None
    span: Span = field(compare=False)
    trigger_span: Span | None = field(compare=False)
    source_span: Span | None = field(compare=False)
    target_span: Span = field(compare=False)

    def label(self, actual_source: str | None = None) -> str:
        """Its name, or ``source->target`` when unnamed."""
        if self.name is not None:
            return self.name
        return f"{actual_source or self.source or '*'}->{self.target}"

    def text(self) -> str:
        """A canonical rendering of every part of the transition, used to compare programs
        (computed once per transition and the moved copies of it)."""
        return memo(self, _transition_text)


def transition_texts(transitions: Iterable[Transition]) -> list[str]:
    """`Transition.text` of each transition (in one loop: a machine may have thousands)."""
    return memos(transitions, _transition_text)


def _transition_text(transition: Transition) -> str:
    trigger = transition.trigger
    if trigger is None:
        shown = ""
    elif type(trigger) is Block:
        shown = f" [{trigger.text}]"
    else:
        shown = f" {trigger}"
    name = f" {transition.name}" if transition.name else ""
    if transition.kind == "wildcard":
        return f"(on{shown} *-> {transition.target}{name})"
    return f"({transition.kind}{shown} {transition.source} -> {transition.target}{name})"


@dataclass(frozen=True, slots=True)
class State(Positioned):
    """A state: entry items (blocks and spawns, in order), running and exit blocks, and the
    machines nested in it."""

    name: str
    onentry: tuple[Block | Spawn, ...]
    running: Block | None
    onexit: Block | None
    machines: tuple[Machine, ...]
    span: Span = field(compare=False)
    name_span: Span | None = field(compare=False, default=None)


@dataclass(frozen=True, slots=True)
class Machine(Positioned):
    """A state machine; `path` is its lexical path, e.g. ``follower/looking/lookalgo``."""

    name: str
    path: str
    states: tuple[State, ...]
    variables: tuple[Var, ...]
    events: tuple[Event, ...]
    transitions: tuple[Transition, ...]
    span: Span = field(compare=False)
    name_span: Span | None = field(compare=False, default=None)

    def state(self, name: str) -> State | None:
        for state in self.states:
            if state.name == name:
                return state
        return None

    def event(self, name: str) -> Event | None:
        for event in self.events:
            if event.name == name:
                return event
        return None


@dataclass(frozen=True, slots=True)
class Import(Positioned):
    """``(import 'path.lrp')``: the exported machines and the globals of a module; `path` is
    relative to the importing file."""

    path: str
    span: Span = field(compare=False)
    path_span: Span = field(compare=False)


@dataclass(frozen=True, slots=True)
class Export(Positioned):
    """``(export name ...)``: the machines a module offers to the programs importing it."""

    names: tuple[str, ...]
    span: Span = field(compare=False)
    name_spans: tuple[Span, ...] = field(compare=False)


@dataclass(frozen=True, slots=True)
class Module:
    """A module a linked program imported (directly or not): its file, text and exports."""

    filename: str
    source: str = field(repr=False)
    exports: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Program:
    """A whole parsed program: globals, top-level machines and top-level spawns.

    `imports` and `exports` are the program's own clauses. A program linked with its modules
    (`lrp.language.modules.load`) also holds their exported and private machines and their
    globals, with spans naming their files, and lists the modules in `modules`.
    """

    variables: tuple[Var, ...]
    machines: tuple[Machine, ...]
    spawns: tuple[Spawn, ...]
    source: str = field(compare=False, repr=False)
    filename: str = field(compare=False, default="<program>")
    imports: tuple[Import, ...] = ()
    exports: tuple[Export, ...] = ()
    modules: tuple[Module, ...] = field(compare=False, repr=False, default=())

    def file_of(self, span: Span) -> str:
        """The file a span of this program is in."""
        return span.file or self.filename

    def source_of(self, span: Span) -> str | None:
        """The text of the file a span of this program is in (None: a module not linked)."""
        if span.file is None:
            return self.source
        return next((m.source for m in self.modules if m.filename == span.file), None)

    def all_machines(self) -> list[Machine]:
        """Every machine, nested ones included, outer before inner, in textual order."""
        return machines_within(self.machines)


def machines_within(roots: Iterable[Machine]) -> list[Machine]:
    """`roots` and every machine nested in them, outer before inner, in textual order."""
    found: list[Machine] = []

    def visit(machine: Machine) -> None:
        found.append(machine)
        for state in machine.states:
            for nested in state.machines:
                visit(nested)

    for root in roots:
        visit(root)
    return found
