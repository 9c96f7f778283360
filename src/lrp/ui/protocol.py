"""The wire format of docs/protocol.md: JSON for the program's structure, the live state
and notifications, and validation of what pages send.

Pure functions of runtime values (no I/O, no threads), so every message a page can get is
testable without a server. `PROTOCOL_VERSION` is the number in the spec.
"""

from __future__ import annotations

import ast
import json
import math
from dataclasses import dataclass
from typing import Any

from ..language import Program
from ..language.errors import Diagnostic
from ..language.syntax import Block, Machine, Spawn, State, Transition
from ..runtime.records import Notification, UpdateResult
from ..runtime.snapshot import to_json
from ..runtime.view import InstanceView, RunView
from . import PROTOCOL_VERSION

MAX_MESSAGE_BYTES = 1024 * 1024
MAX_DELAY_MS = 10_000.0
ACTIONS = ("pause", "resume", "step", "restart", "interrupt")


class ProtocolError(Exception):
    """A page's message that cannot be used: `code` and a one-line `message` for the reply."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


def encode(message: dict[str, Any]) -> str:
    if type(message) is Encoded:
        return message.text
    return json.dumps(message, separators=(",", ":"), allow_nan=False)


class Encoded(dict[str, Any]):
    """A message whose JSON text was made once (`encode` returns it): a `program` goes to
    every page alike. Its dict holds only what routing reads (`type` and the version);
    a `program` also keeps the JSON of each machine's parts (`machines`), which a
    `program_delta` is made from (`lrp.ui.program_delta`)."""

    __slots__ = ("machines", "text")

    def __init__(self, text: str, machines: tuple[MachineText, ...] = (),
                 **fields: Any) -> None:
        super().__init__(fields)
        self.text = text
        self.machines = machines


@dataclass(frozen=True, slots=True)
class MachineText:
    """One machine of a `program` as JSON: `text` whole, and the parts it is made of (its
    fields before `states` as an object, `variables` and `events` as an object, and the
    JSON of each state and transition)."""

    path: str
    text: str
    head: str
    names: str
    states: tuple[str, ...]
    transitions: tuple[str, ...]


# -- structure -----------------------------------------------------------------------------


def _transition(position: int, transition: Transition) -> dict[str, Any]:
    trigger = transition.trigger
    inline = isinstance(trigger, Block)
    return {
        "id": position, "kind": transition.kind, "name": transition.name,
        "label": transition.label(), "source": transition.source, "target": transition.target,
        "inline": inline,
        "trigger": f"[{trigger.text}]" if isinstance(trigger, Block) else trigger,
        "ontime": trigger if transition.kind == "ontime" else None,
        "line": transition.span.line,
    }


def _machine_head(machine: Machine) -> dict[str, Any]:
    parts = machine.path.split("/")
    parent = "/".join(parts[:-2]) or None  # machine paths alternate machine/state/machine
    return {"path": machine.path, "name": machine.name, "line": machine.span.line,
            "parent": parent}


def _state_key(state: State) -> tuple[Any, ...]:
    """What a state's part of the message is made of (`_state` of it), hashable."""
    return (state.name, state.span.line, tuple(m.path for m in state.machines),
            tuple(item.machine for item in state.onentry if isinstance(item, Spawn)))


def _state(key: tuple[Any, ...]) -> dict[str, Any]:
    name, line, machines, spawns = key
    return {"name": name, "line": line, "machines": list(machines), "spawns": list(spawns)}


def _machine_names(machine: Machine) -> dict[str, Any]:
    return {"variables": [v.name for v in machine.variables],
            "events": [e.name for e in machine.events]}


def _machine(machine: Machine) -> dict[str, Any]:
    return {
        **_machine_head(machine),
        "states": [_state(_state_key(s)) for s in machine.states],
        **_machine_names(machine),
        "transitions": [_transition(i, t) for i, t in enumerate(machine.transitions)],
    }


def program_message(program: Program, version: int) -> dict[str, Any]:
    return {"type": "program", "program_version": version, "filename": program.filename,
            "machines": [_machine(m) for m in program.all_machines()]}


class ProgramEncoder:
    """`program` messages as JSON text, byte for byte `encode(program_message(...))`, made
    from the JSON of each machine, state and transition kept across versions: a keystroke
    in a 300-state machine changes one state, and encoding the other 600 elements again
    cost the server about 2 ms per edit. A node the re-parse reused (the same object: syntax
    nodes are immutable) is found by identity, which costs far less than building its key
    (reading a state's key alone cost about 1 ms per edit for 300 states); a node made anew
    with the same content by its key. One per document (nothing is shared between runs);
    the keyed JSON is forgotten once it holds `limit` elements, the identities after each
    message but those of the newest version."""

    def __init__(self, limit: int = 50_000) -> None:
        self._json: dict[tuple[Any, ...], str] = {}
        self._limit = limit
        # id(node) -> (node, its JSON) of the last message's nodes (holding the node keeps
        # its id from being reused); a transition's JSON also depends on its position.
        self._machines: dict[int, tuple[Machine, MachineText]] = {}
        self._states: dict[int, tuple[State, str]] = {}
        self._transitions: dict[int, tuple[Transition, int, str]] = {}
        self._seen: tuple[dict[int, Any], dict[int, Any], dict[int, Any]] = ({}, {}, {})

    def message(self, program: Program, version: int) -> Encoded:
        if len(self._json) > self._limit:
            self._json.clear()
        self._seen = ({}, {}, {})
        head = encode({"type": "program", "program_version": version,
                       "filename": program.filename})
        machines = tuple(self._machine(m) for m in program.all_machines())
        self._machines, self._states, self._transitions = self._seen
        text = ",".join(m.text for m in machines)
        return Encoded(f'{head[:-1]},"machines":[{text}]}}', machines, type="program",
                       program_version=version)

    def _machine(self, machine: Machine) -> MachineText:
        known = self._machines.get(id(machine))
        if known is not None and known[0] is machine:
            self._seen[0][id(machine)] = known
            self._keep_parts(machine)
            return known[1]
        head = encode(_machine_head(machine))
        states = tuple(self._state(s) for s in machine.states)
        names = encode(_machine_names(machine))
        transitions = tuple(self._transition(i, t) for i, t in enumerate(machine.transitions))
        text = (f'{head[:-1]},"states":[{",".join(states)}],{names[1:-1]},'
                f'"transitions":[{",".join(transitions)}]}}')
        made = MachineText(machine.path, text, head, names, states, transitions)
        self._seen[0][id(machine)] = (machine, made)
        return made

    def _keep_parts(self, machine: Machine) -> None:
        """The states and transitions of a machine found whole, kept for the next version
        (whose machine is likely new, with most of these nodes in it)."""
        states, transitions = self._seen[1], self._seen[2]
        for state in machine.states:
            known = self._states.get(id(state))
            if known is not None and known[0] is state:
                states[id(state)] = known
        for transition in machine.transitions:
            moved = self._transitions.get(id(transition))
            if moved is not None and moved[0] is transition:
                transitions[id(transition)] = moved

    def _state(self, state: State) -> str:
        known = self._states.get(id(state))
        if known is not None and known[0] is state:
            self._seen[1][id(state)] = known
            return known[1]
        key = _state_key(state)
        text = self._json.get(key)
        if text is None:
            text = self._json[key] = encode(_state(key))
        self._seen[1][id(state)] = (state, text)
        return text

    def _transition(self, position: int, transition: Transition) -> str:
        known = self._transitions.get(id(transition))
        if known is not None and known[0] is transition and known[1] == position:
            self._seen[2][id(transition)] = known
            return known[2]
        trigger = transition.trigger
        key = (position, transition.kind, transition.name, transition.source,
               transition.target, transition.span.line,
               ("block", trigger.text) if isinstance(trigger, Block) else trigger,
               type(trigger))
        text = self._json.get(key)
        if text is None:
            text = self._json[key] = encode(_transition(position, transition))
        self._seen[2][id(transition)] = (transition, position, text)
        return text


def diagnostic_json(diagnostic: Diagnostic) -> dict[str, Any]:
    region = diagnostic.region
    return {"line": region.line, "column": region.column, "end_line": region.end_line,
            "end_column": region.end_column, "severity": diagnostic.severity,
            "message": diagnostic.message, "code": diagnostic.code or None}


# -- live state ----------------------------------------------------------------------------


def _instance(instance: InstanceView) -> dict[str, Any]:
    return {
        "path": instance.path, "machine": instance.machine, "state": instance.state,
        "parent": instance.parent, "entered_ms": instance.entered_ms,
        "last_transition": instance.last_transition,
        "last_transition_ms": instance.last_transition_ms,
        "timers": [{"id": t.transition_id, "label": t.label, "total_ms": _finite(t.total_ms),
                    "elapsed_ms": None} for t in instance.timers],
    }


def _finite(value: float | None) -> float | None:
    return value if value is None or math.isfinite(value) else None


@dataclass(frozen=True, slots=True)
class Frame:
    """The JSON of one published view, built once and diffed per page."""

    time_ms: float
    step: int
    program_version: int
    instances: tuple[dict[str, Any], ...]
    instance_keys: tuple[tuple[Any, ...], ...]
    variables: dict[str, dict[str, Any]]


def build_frame(view: RunView) -> Frame:
    instances = tuple(_instance(i) for i in view.instances)
    for data in instances:
        for timer in data["timers"]:
            timer["elapsed_ms"] = view.time_ms - data["entered_ms"]
    keys = tuple((i.path, i.state, i.entered_ms, i.last_transition, i.timers)
                 for i in view.instances)
    variables = {"": {k: to_json(v) for k, v in view.globals.items()}}
    for instance in view.instances:
        variables[instance.path] = {k: to_json(v) for k, v in instance.variables.items()}
    return Frame(view.time_ms, view.step, view.program_version, instances, keys, variables)


def variable_changes(before: dict[str, dict[str, Any]] | None,
                     after: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """The values of `after` that differ from `before` (all of them when None)."""
    if before is None:
        return {scope: dict(values) for scope, values in after.items()}
    changes: dict[str, dict[str, Any]] = {}
    for scope, values in after.items():
        old = before.get(scope, {})
        changed = {k: v for k, v in values.items() if k not in old or old[k] != v
                   or type(old[k]) is not type(v)}
        if changed:
            changes[scope] = changed
    return changes


def notification_json(item: Notification, filename: str) -> dict[str, Any]:
    return {"kind": item.kind, "severity": item.severity, "message": item.message,
            "instance": item.path, "file": filename, "line": item.line,
            "column": item.column, "time_ms": item.time}


def server_notification(kind: str, message: str, filename: str, severity: str = "info",
                        time_ms: float | None = None) -> dict[str, Any]:
    return {"kind": kind, "severity": severity, "message": message, "instance": "",
            "file": filename, "line": None, "column": None, "time_ms": time_ms}


def update_message(result: UpdateResult, program_version: int,
                   text_version: int) -> dict[str, Any]:
    reason = result.reason
    if result.error is not None:
        reason = result.error.diagnostic.headline()
    return {"type": "update", "program_version": program_version,
            "text_version": text_version, "applied": result.applied,
            "restarted": result.restarted, "reason": reason, "added": list(result.added),
            "removed": list(result.removed), "changed": list(result.changed),
            "summary": result.summary()}


# -- what pages send -----------------------------------------------------------------------


def decode(raw: str | bytes | None) -> dict[str, Any]:
    """A page's frame as a message object with a `type`; ProtocolError otherwise."""
    if raw is None or isinstance(raw, bytes):
        raise ProtocolError("binary", "messages are JSON text frames, not binary ones")
    surrogate = False  # a lone surrogate character in the frame itself
    size = len(raw)
    if size <= MAX_MESSAGE_BYTES and not raw.isascii():
        try:
            size = len(raw.encode("utf-8"))  # the only time the frame is encoded
        except UnicodeEncodeError:
            size, surrogate = len(raw.encode("utf-8", "surrogatepass")), True
    if size > MAX_MESSAGE_BYTES:
        raise ProtocolError("too-large", f"message larger than {MAX_MESSAGE_BYTES} bytes")
    try:
        message = json.loads(raw)
    except (ValueError, RecursionError) as error:
        raise ProtocolError("bad-json", f"not JSON: {str(error)[:120]}") from None
    if not isinstance(message, dict):
        raise ProtocolError("bad-message", "a message is a JSON object with a 'type'")
    if surrogate or _may_not_be_text(raw):
        try:
            json.dumps(message, ensure_ascii=False).encode("utf-8")
        except (UnicodeEncodeError, RecursionError):
            raise ProtocolError("bad-json", "not valid text: a lone surrogate (\\ud800) or "
                                "nesting too deep") from None
    if not isinstance(message.get("type"), str):
        raise ProtocolError("bad-message", "a message needs a 'type' string")
    return message


#: Nesting that a message's JSON may reach without being written back to check it.
SHALLOW = 500


def _may_not_be_text(raw: str) -> bool:
    """Whether a frame that parsed and holds no lone surrogate character (`decode` found
    those when it measured the frame) may still make one, or nest too deeply to be
    written: only a `\\u` escape makes one, and only as many brackets as it has nest.
    Writing the message back to find out cost as much as parsing it (a 300-state
    program's edit: 12 kB), for what almost no frame holds."""
    return "\\u" in raw or raw.count("{") + raw.count("[") >= SHALLOW


def field(message: dict[str, Any], name: str, kind: type | tuple[type, ...]) -> Any:
    """`message[name]`, which must be of `kind` (booleans are never numbers)."""
    value = message.get(name)
    wrong = value is None or isinstance(value, bool) and kind is not bool
    if wrong or not isinstance(value, kind):
        shown = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise ProtocolError("bad-message",
                            f"'{message.get('type')}' needs '{name}' as {shown}")
    return value


def literal(text: str) -> Any:
    """A Python literal, by `ast.literal_eval` (never `eval`); ProtocolError otherwise."""
    if len(text) > 100_000:
        raise ProtocolError("bad-literal", "value too long (at most 100000 characters)")
    try:
        return ast.literal_eval(text.strip())
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError) as error:
        detail = error.msg if isinstance(error, SyntaxError) else str(error)
        raise ProtocolError(
            "bad-literal", f"not a Python literal ({detail}): write a number, a string in "
            "quotes, True/False/None, or a list, tuple, dict or set of those") from None


def delay_ms(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or \
            not 0 <= value <= MAX_DELAY_MS:
        raise ProtocolError("bad-message", f"'delay' needs 'ms' from 0 to {MAX_DELAY_MS:g}")
    return float(value)


def hello_message(**fields: Any) -> dict[str, Any]:
    return {"type": "hello", "protocol": PROTOCOL_VERSION, **fields}
