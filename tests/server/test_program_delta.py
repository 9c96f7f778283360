"""`program_delta`: applied to the program a page has, it gives the new `program` exactly,
through a chain of edits; a page that asks for deltas gets them, one that does not gets the
`program` whole."""

from __future__ import annotations

import json
from typing import Any

from lrp import parse
from lrp.ui.program_delta import program_delta, splice
from lrp.ui.protocol import Encoded, ProgramEncoder

from .conftest import COUNTER
from .test_program_encoding import EDITS


def applied(base: dict[str, Any], delta: dict[str, Any]) -> dict[str, Any]:
    """A client's reading of a delta (docs/protocol.md), written from the spec."""
    assert delta["type"] == "program_delta"
    assert delta["base_version"] == base["program_version"]
    machines = {m["path"]: m for m in base["machines"]}
    out = []
    for entry in delta["machines"]:
        if isinstance(entry, str):
            out.append(machines[entry])
            continue
        machine = dict(entry)
        for key in ("states", "transitions"):
            if isinstance(entry[key], dict):
                edit, old = entry[key], machines[entry["path"]][key]
                machine[key] = old[:edit["at"]] + edit["insert"] + old[edit["at"] + edit["remove"]:]
        out.append(machine)
    return {"type": "program", "program_version": delta["program_version"],
            "filename": base["filename"], "machines": out}


def encoded_chain(texts: list[str]) -> list[Encoded]:
    encoder = ProgramEncoder()
    return [encoder.message(parse(text, "ring.lrp"), version)
            for version, text in enumerate(texts, start=1)]


def test_splice_keeps_the_common_start_and_end() -> None:
    def texts(*values: Any) -> tuple[str, ...]:
        return tuple(json.dumps(v) for v in values)

    def spliced(before: tuple[str, ...], after: tuple[str, ...]) -> dict[str, Any]:
        return json.loads(splice(before, after))

    assert spliced(texts("a", "b", "c"), texts("a", "x", "c")) == {
        "at": 1, "remove": 1, "insert": ["x"]}
    assert spliced(texts(1, 2), texts(1, 2)) == {"at": 2, "remove": 0, "insert": []}
    assert spliced(texts(1, 1), texts(1, 1, 1)) == {"at": 2, "remove": 0, "insert": [1]}
    assert spliced(texts(1, 2, 3), ()) == {"at": 0, "remove": 3, "insert": []}
    assert spliced((), texts(1)) == {"at": 0, "remove": 0, "insert": [1]}


def test_each_delta_of_a_chain_of_edits_gives_the_next_program_exactly() -> None:
    # every pair, not only neighbours: a page may have missed versions (`program` is
    # latest-only in its outbox), and its delta is from the one it has
    messages = encoded_chain(EDITS)
    for base in messages:
        for new in messages:
            delta = program_delta(base, new)
            if delta is None:
                continue
            assert applied(json.loads(base.text), json.loads(delta)) == json.loads(new.text)


def test_a_renamed_state_is_sent_as_that_state_alone() -> None:
    big = "(machine big\n" + "".join(f"  (state s{i})\n" for i in range(300)) + \
        "".join(f"  (ontime 50 s{i} -> s{(i + 1) % 300})\n" for i in range(300)) + \
        "  (state k0))\n(spawn big s0)\n"
    base, new = encoded_chain([big, big.replace("(state k0)", "(state k01)")])
    delta = json.loads(program_delta(base, new) or "null")
    machine = delta["machines"][0]
    assert machine["states"] == {"at": 300, "remove": 1, "insert": [
        {"name": "k01", "line": 602, "machines": [], "spawns": []}]}
    assert machine["transitions"] == {"at": 300, "remove": 0, "insert": []}
    assert len(program_delta(base, new) or "") < len(new.text) / 50


def test_unchanged_machines_are_named_and_a_delta_no_shorter_is_not_made() -> None:
    ring, same = encoded_chain([EDITS[0], EDITS[0]])
    delta = json.loads(program_delta(ring, same) or "null")
    assert delta["machines"] == ["ring", "ring/c/inner"]
    other = encoded_chain([COUNTER])[0]
    assert program_delta(ring, other) is None  # nothing in common: the program is shorter
    assert program_delta(Encoded(ring.text, type="program", program_version=1), same) is None


def test_a_page_that_asks_gets_deltas_and_one_that_does_not_the_program(server) -> None:
    asking, plain = server.page(), server.page()
    assert asking.hello["program_deltas"] is True
    asking.send("program_deltas")
    asking.send("ping")
    asking.of("pong")  # the request was read before the edit below
    text = COUNTER.replace("(state other)", "(state other)\n  (state third)")
    asking.send("edit", text=text, base_version=asking.hello["text_version"])
    delta = asking.of("program_delta")
    whole = plain.of("program")
    assert delta["program_version"] == whole["program_version"]
    assert applied(asking.hello["program"], delta) == whole
    assert not [m for m in asking.seen if m["type"] == "program"]
    asking.close()
    plain.close()
