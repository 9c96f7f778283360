"""The parser: tokens to a frozen `Program`, or an `LRPSyntaxError` naming what and where.

A recursive descent over the s-expression grammar. Misplaced clauses name what is allowed
in that place; duplicate names in one scope name both positions.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import groupby
from typing import Any

from .blocks import compile_block
from .errors import LRPSyntaxError, Span
from .lexer import Lexer, Token, normalize_newlines
from .reuse import ItemRuns
from .syntax import Block, Event, Export, Import, Machine, Program, Spawn, State, Transition, Var

TOP_LEVEL = ("var", "machine", "spawn", "import", "export")
IN_MACHINE = ("state", "var", "event", "on", "eps", "ontime")
IN_STATE = ("onentry", "running", "onexit", "machine")
IN_ONENTRY = ("spawn",)
MAX_NESTING = 50  # machines inside states inside machines...; far beyond any real program
WHERE = {
    TOP_LEVEL: "at top level", IN_MACHINE: "in a machine", IN_STATE: "in a state",
    IN_ONENTRY: "in an onentry",
}


def _describe(token: Token) -> str:
    if token.kind == "eof":
        return "end of file"
    if token.kind == "block":
        return "a block"
    return repr(token.text)


class Parser:
    """Reads tokens into syntax nodes. `reuse` finds blocks already compiled, by their text
    and exact span (a re-parse passes the old program's, moved to where they now are);
    `runs`, items of an old program the edit left as they were (see `ReusingParser`)."""

    def __init__(self, text: str, filename: str, tokens: list[Token] | None = None,
                 reuse: Callable[[str, Span], Block | None] | None = None,
                 runs: ItemRuns | None = None) -> None:
        self.source = text
        self.filename = filename
        if tokens is None:
            lines = runs.new_starts if runs is not None else None
            tokens = Lexer(text, filename, lines, runs).tokens()
        self.tokens = tokens
        self.index = 0
        self.reuse = reuse
        self.runs = runs

    # -- token helpers -------------------------------------------------------------------

    def peek(self) -> Token:
        return self.tokens[self.index]

    def take(self) -> Token:
        token = self.tokens[self.index]
        if token.kind != "eof":
            self.index += 1
        return token

    def error(self, message: str, span: Span, hint: str | None = None) -> LRPSyntaxError:
        width = span.end_column - span.column if span.end_line == span.line else 1
        return LRPSyntaxError(
            message, span.line, span.column,
            filename=self.filename, source=self.source, width=width, hint=hint,
        )

    def expect(self, kind: str, what: str) -> Token:
        token = self.peek()
        if token.kind != kind:
            raise self.error(f"expected {what}, got {_describe(token)}", token.span)
        return self.take()

    def name(self, what: str) -> Token:
        return self.expect("name", what)

    def close(self, opener: Token, what: str) -> Token:
        token = self.peek()
        if token.kind == "eof":
            raise self.error(
                f"unclosed '(' of this {what}: the file ends before its ')'", opener.span
            )
        if token.kind != ")":
            raise self.error(f"expected ')' to close {what}, got {_describe(token)}", token.span)
        return self.take()

    def block(self, token: Token) -> Block:
        if self.reuse is not None:
            known = self.reuse(token.text, token.span)
            if known is not None:
                return known
        code = compile_block(
            token.text, token.span.line, token.first_column,
            filename=self.filename, source=self.source,
        )
        return Block(token.text, token.span, code)

    def expect_block(self, what: str) -> Block:
        return self.block(self.expect("block", what))

    def clause(self, allowed: tuple[str, ...]) -> tuple[Token, Token]:
        """Read ``(`` and the clause keyword, checking it is allowed here."""
        opener = self.peek()
        if opener.kind != "(":
            raise self.error(
                f"expected '(' to start one of: {', '.join(allowed)}; got {_describe(opener)}",
                opener.span,
            )
        self.take()
        keyword = self.peek()
        if keyword.kind != "name" or keyword.text not in allowed:
            place = WHERE[allowed]
            shown = _describe(keyword)
            everywhere = TOP_LEVEL + IN_MACHINE + IN_STATE
            if keyword.kind == "name" and keyword.text in everywhere:
                message = f"'{keyword.text}' is not allowed {place}"
            else:
                message = f"unknown clause {shown} {place}"
            raise self.error(f"{message}; allowed here: {', '.join(allowed)}", keyword.span)
        self.take()
        return opener, keyword

    # -- grammar -------------------------------------------------------------------------

    def program(self) -> Program:
        return build_program(self.program_items(), self.source, self.filename)

    def taken_run(self, items: list[Any], seen: Seen, path: str | None) -> bool:
        """Take the run of old items the current ``reused`` token stands for, as top-level
        items (`path` None) or as items of the machine at `path`, if they belong there and
        name nothing `seen` holds; else leave the token (to be read as text)."""
        assert self.runs is not None
        run = self.runs.run(self.tokens[self.index].span)
        taken = run.top_level() if path is None else run.in_machine(path)
        if taken is None:
            return False
        named = []
        for group in taken:  # each of one kind, its names unique (they were in the old scope)
            kind = _UNIQUE.get(type(group[0]))
            if kind is not None:
                names = [item.name for item in group]
                known = seen.get(kind)
                if known is not None and not known.keys().isdisjoint(names):
                    return False  # a duplicate: reading the text names both, in textual order
                named.append((kind, names, group))
        for kind, names, group in named:
            known = seen.get(kind)
            if known is None:
                known = seen[kind] = {}
            known.update(zip(names, group, strict=True))
        for group in taken:
            items.extend(group)
        self.index += 1
        return True

    def program_items(self) -> list[TopItem]:
        """Top-level items up to the end of the tokens, in textual order."""
        items: list[TopItem] = []
        seen: Seen = {}
        while True:
            if self.tokens[self.index].kind == "reused" and self.taken_run(items, seen, None):
                continue
            if self.peek().kind == "eof":
                break
            opener, keyword = self.clause(TOP_LEVEL)
            if keyword.text == "var":
                var = self.var(opener)
                self.unique(seen, "var", var.name, var.span, "at top level")
                items.append(var)
            elif keyword.text == "machine":
                machine = self.machine(opener, keyword, "")
                self.unique(seen, "machine", machine.name, machine.span, "at top level")
                items.append(machine)
            elif keyword.text == "import":
                items.append(self.import_(opener))
            elif keyword.text == "export":
                items.append(self.export(opener))
            else:
                items.append(self.spawn(opener))
        return items

    def import_(self, opener: Token) -> Import:
        path = self.expect("string", "a quoted file path after 'import', e.g. 'movements.lrp'")
        end = self.close(opener, "import")
        if len(path.text) <= 2:
            raise self.error("empty module path in import", path.span)
        return Import(path.text[1:-1], opener.span.to(end.span), path.span)

    def export(self, opener: Token) -> Export:
        names: list[Token] = [self.name("a machine name after 'export'")]
        while self.peek().kind == "name":
            names.append(self.take())
        end = self.close(opener, "export")
        return Export(tuple(t.text for t in names), opener.span.to(end.span),
                      tuple(t.span for t in names))

    def unique(
        self, seen: Seen, kind: str, name: str, span: Span, scope: str
    ) -> None:
        names = seen.get(kind)
        if names is None:
            names = seen[kind] = {}
        found = names.get(name)
        if found is not None:
            first = found if type(found) is Span else found.span
            named = f"{kind} '{name}'" if name else kind
            raise self.error(
                f"duplicate {named} {scope}: first defined at "
                f"{first.line}:{first.column}, again at {span.line}:{span.column}",
                span,
            )
        names[name] = span

    def var(self, opener: Token) -> Var:
        name = self.name("a variable name after 'var'")
        self.expect(":=", f"':=' after 'var {name.text}'")
        init = self.expect_block(f"a block [..] with the initial value of '{name.text}'")
        end = self.close(opener, f"var '{name.text}'")
        return Var(name.text, init, opener.span.to(end.span), name.span)

    def spawn(self, opener: Token) -> Spawn:
        machine = self.name("a machine name after 'spawn'")
        state = self.name(f"the start state of machine '{machine.text}' after its name")
        end = self.close(opener, "spawn")
        return Spawn(machine.text, state.text, opener.span.to(end.span), machine.span, state.span)

    def machine(self, opener: Token, keyword: Token, prefix: str) -> Machine:
        name = self.name("a machine name after 'machine'")
        path = f"{prefix}{name.text}"
        if path.count("/") >= 2 * MAX_NESTING:
            raise self.error(
                f"machines nested more than {MAX_NESTING} deep: '{name.text}' is too deep",
                keyword.span,
            )
        items = self.machine_items(path, name.text)
        end = self.close(opener, f"machine '{name.text}'")
        return build_machine(name.text, path, items, opener.span.to(end.span), name.span)

    def machine_items(self, path: str, name: str) -> list[MachineItem]:
        """The items of a machine body up to its ``)`` (or the end of the tokens)."""
        items: list[MachineItem] = []
        seen: Seen = {}
        scope = f"in machine '{name}'"
        while True:
            if self.tokens[self.index].kind == "reused" and self.taken_run(items, seen, path):
                continue
            if self.peek().kind in (")", "eof"):
                break
            item_opener, item = self.clause(IN_MACHINE)
            if item.text == "state":
                state = self.state(item_opener, path)
                self.unique(seen, "state", state.name, state.span, scope)
                items.append(state)
            elif item.text == "var":
                var = self.var(item_opener)
                self.unique(seen, "var", var.name, var.span, scope)
                items.append(var)
            elif item.text == "event":
                event = self.event(item_opener)
                self.unique(seen, "event", event.name, event.span, scope)
                items.append(event)
            else:
                items.append(self.transition(item_opener, item))
        return items

    def state(self, opener: Token, machine_path: str) -> State:
        name = self.name("a state name after 'state'")
        onentry: list[Block | Spawn] = []
        running: Block | None = None
        onexit: Block | None = None
        machines: list[Machine] = []
        seen: Seen = {}
        while self.peek().kind not in (")", "eof"):
            item_opener, item = self.clause(IN_STATE)
            if item.text == "onentry":
                if self.peek().kind == "(":
                    spawn_opener, _ = self.clause(IN_ONENTRY)
                    onentry.append(self.spawn(spawn_opener))
                else:
                    onentry.append(self.expect_block("a block [..] or (spawn ..) after 'onentry'"))
                self.close(item_opener, "onentry")
            elif item.text in ("running", "onexit"):
                block = self.expect_block(f"a block [..] after '{item.text}'")
                end = self.close(item_opener, item.text)
                self.unique(
                    seen, f"'{item.text}' block", "", item_opener.span.to(end.span),
                    f"in state '{name.text}'",
                )
                if item.text == "running":
                    running = block
                else:
                    onexit = block
            else:
                nested = self.machine(item_opener, item, f"{machine_path}/{name.text}/")
                self.unique(
                    seen, "machine", nested.name, nested.span, f"in state '{name.text}'"
                )
                machines.append(nested)
        end = self.close(opener, f"state '{name.text}'")
        return State(
            name.text, tuple(onentry), running, onexit, tuple(machines),
            opener.span.to(end.span), name.span,
        )

    def event(self, opener: Token) -> Event:
        name = self.name("an event name after 'event'")
        block = self.expect_block(f"a block [..] with the condition of event '{name.text}'")
        end = self.close(opener, f"event '{name.text}'")
        return Event(name.text, block, opener.span.to(end.span), name.span)

    def transition(self, opener: Token, keyword: Token) -> Transition:
        trigger: str | int | Block | None = None
        trigger_span: Span | None = None
        if keyword.text == "on":
            token = self.peek()
            if token.kind == "block":
                trigger = self.block(self.take())
            elif token.kind == "name":
                trigger = self.take().text
            else:
                raise self.error(
                    f"expected an event name or an inline event [..] after 'on', "
                    f"got {_describe(token)}", token.span,
                )
            trigger_span = token.span
        elif keyword.text == "ontime":
            token = self.peek()
            if token.kind == "int":
                if len(token.text) > 18:  # int() refuses 4,300 digits; no robot waits 10**18 ms
                    raise self.error(
                        f"timeout {token.text[:20]}... is too large: at most 18 digits of ms",
                        token.span,
                    )
                trigger = int(self.take().text)
            elif token.kind == "name":
                trigger = self.take().text
            else:
                raise self.error(
                    "expected a timeout in ms (an integer or a variable name) after 'ontime', "
                    f"got {_describe(token)}", token.span,
                )
            trigger_span = token.span
        source: Token | None = None
        kind = keyword.text
        if kind == "on" and self.peek().kind == "*->":
            self.take()
            kind = "wildcard"
        else:
            source = self.name(f"the source state of the '{keyword.text}' transition")
            arrow = self.peek()
            if arrow.kind == "*->" and keyword.text == "on":
                raise self.error("a wildcard '*->' takes no source state", arrow.span)
            self.expect("->", f"'->' after source state '{source.text}'")
        target = self.name("the target state after the arrow")
        name: str | None = None
        if self.peek().kind == "name":
            name = self.take().text
        end = self.close(opener, "transition")
        return Transition(
            kind,  # type: ignore[arg-type]
            trigger,
            source.text if source else None,
            target.text,
            name,
            opener.span.to(end.span),
            trigger_span,
            source.span if source else None,
            target.span,
        )


class ReusingParser(Parser):
    """A parser given `runs`: a ``reused`` token where its items do not belong (a state in
    a state, say: the edit changed the structure around it) is read as the text it covers,
    so that the parse fails, or goes on, exactly as it would without runs."""

    def peek(self) -> Token:
        token = self.tokens[self.index]
        if token.kind == "reused":
            assert self.runs is not None
            start = self.runs.new_starts[token.span.line - 1] + token.span.column - 1
            end = self.runs.run(token.span).end
            lexer = Lexer(self.source, self.filename, self.runs.new_starts)
            self.tokens[self.index:self.index + 1] = lexer.tokens(start, end)[:-1]
            token = self.tokens[self.index]
        return token


TopItem = Var | Machine | Spawn | Import | Export
MachineItem = State | Var | Event | Transition
Seen = dict[str, dict[str, Any]]  # kind -> name -> the span, or the node, of its first
_UNIQUE: dict[type, str] = {Var: "var", Machine: "machine", State: "state", Event: "event"}


def build_program(items: list[TopItem], source: str, filename: str) -> Program:
    """A Program from its top-level items in textual order."""
    variables, machines, spawns, imports, exports = _by_kind(items, _TOP_KINDS)
    return Program(variables, machines, spawns, source, filename, imports, exports)


def build_machine(
    name: str, path: str, items: list[MachineItem], span: Span, name_span: Span | None
) -> Machine:
    """A Machine from its items in textual order."""
    states, variables, events, transitions = _by_kind(items, _MACHINE_KINDS)
    return Machine(name, path, states, variables, events, transitions, span, name_span)


_TOP_KINDS = (Var, Machine, Spawn, Import, Export)
_MACHINE_KINDS = (State, Var, Event, Transition)


def _by_kind(items: list[Any], kinds: tuple[type, ...]) -> list[tuple[Any, ...]]:
    """The items of each kind, in their order: one pass, as a machine has thousands."""
    groups: list[list[Any]] = [[] for _ in kinds]
    add = {kind: group.extend for kind, group in zip(kinds, groups, strict=True)}
    for kind, run in groupby(items, type):  # runs: the items a re-read took as they were
        add[kind](run)
    return [tuple(group) for group in groups]


def parse(text: str, filename: str = "<program>") -> Program:
    """Parse LRP program text into a frozen `Program`.

    Raises `LRPSyntaxError` (with `.message`, `.line`, `.column`) for any problem.
    """
    return Parser(normalize_newlines(text), filename).program()
