"""Printing a `Program` back as LRP text, in one canonical layout.

`parse(format_program(p))` is `p` again, up to layout, comments and the indentation of block
text (a property test checks it). Tools that generate or rewrite programs, such as an editor
adding a state from a diagram, print through here.
"""

from __future__ import annotations

from .syntax import Block, Event, Export, Import, Machine, Program, Spawn, State, Transition, Var

INDENT = "  "


def format_program(program: Program) -> str:
    """The program as text: one item per line, nested items indented by two spaces."""
    items: list[Var | Machine | Spawn | Import | Export] = sorted(
        [*program.imports, *program.exports, *program.variables, *program.machines,
         *program.spawns],
        key=lambda item: (item.span.line, item.span.column),
    )
    return "".join(_item(item, 0) + "\n" for item in items)


def format_item(item: Var | Machine | Spawn | State | Event | Transition, depth: int = 0) -> str:
    """One item (a machine with everything in it, a state, a var...) in the canonical layout."""
    return _item(item, depth)


def format_block(block: Block, indent: str) -> str:
    """A block on a line indented by `indent`: inline when it is one line without a comment,
    else starting on the line after ``[``, one level deeper than that line."""
    text = block.text
    if "\n" not in text and "#" not in text:
        return f"[{text}]"
    inner = indent + INDENT
    lines = text.split("\n")
    body = "\n".join(inner + line if line else "" for line in lines)
    if "#" in lines[-1]:  # a comment would swallow the "]"
        return f"[\n{body}\n{inner}]"
    return f"[\n{body}]"


def _item(item: object, depth: int) -> str:
    prefix = INDENT * depth
    if isinstance(item, Var):
        return f"{prefix}(var {item.name} := {format_block(item.init, prefix)})"
    if isinstance(item, Spawn):
        return f"{prefix}(spawn {item.machine} {item.state})"
    if isinstance(item, Import):
        quote = '"' if "'" in item.path else "'"
        return f"{prefix}(import {quote}{item.path}{quote})"
    if isinstance(item, Export):
        return f"{prefix}(export {' '.join(item.names)})"
    if isinstance(item, Event):
        return f"{prefix}(event {item.name} {format_block(item.block, prefix)})"
    if isinstance(item, Transition):
        return prefix + _transition(item, prefix)
    if isinstance(item, State):
        return _state(item, depth)
    assert isinstance(item, Machine)
    return _machine(item, depth)


def _machine(machine: Machine, depth: int) -> str:
    items: list[object] = sorted(
        [*machine.states, *machine.variables, *machine.events, *machine.transitions],
        key=lambda item: (item.span.line, item.span.column),  # type: ignore[attr-defined]
    )
    lines = [f"{INDENT * depth}(machine {machine.name}"]
    lines += [_item(item, depth + 1) for item in items]
    return "\n".join(lines) + ")"


def _state(state: State, depth: int) -> str:
    prefix = INDENT * (depth + 1)
    clauses: list[str] = []
    for entry in state.onentry:
        if isinstance(entry, Spawn):
            clauses.append(f"{prefix}(onentry (spawn {entry.machine} {entry.state}))")
        else:
            clauses.append(f"{prefix}(onentry {format_block(entry, prefix)})")
    for keyword, block in (("running", state.running), ("onexit", state.onexit)):
        if block is not None:
            clauses.append(f"{prefix}({keyword} {format_block(block, prefix)})")
    clauses += [_machine(nested, depth + 1) for nested in state.machines]
    if not clauses:
        return f"{INDENT * depth}(state {state.name})"
    return "\n".join([f"{INDENT * depth}(state {state.name}", *clauses]) + ")"


def _transition(transition: Transition, indent: str) -> str:
    keyword = "on" if transition.kind == "wildcard" else transition.kind
    head = f"({keyword} "
    trigger = transition.trigger
    if isinstance(trigger, Block):
        shown = format_block(trigger, indent) + " "
    elif trigger is None:
        shown = ""
    else:
        shown = f"{trigger} "
    if transition.kind == "wildcard":
        arrow = f"*-> {transition.target}"
    else:
        arrow = f"{transition.source} -> {transition.target}"
    name = f" {transition.name}" if transition.name else ""
    return f"{head}{shown}{arrow}{name})"
