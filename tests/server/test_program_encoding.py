"""The `program` message made from kept JSON pieces is the one made whole, byte for byte,
through a chain of edits that change, add, move and remove states and transitions."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lrp import parse
from lrp.ui.protocol import Encoded, ProgramEncoder, encode, program_message

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.lrp"))

RING = """(var n := [3])
(machine ring
  (state a (onentry [n = n + 1]))
  (state b)
  (state c (machine inner (state x) (state y) (on go x -> y)) (onentry (spawn inner x)))
  (on go a -> b)
  (ontime 500 b -> c t_slow)
  (ontime n c -> a)
  (eps a -> c)
  (on [n > 5] b -> a)
  (on go *-> a back))
(spawn ring a)
"""

EDITS = [
    RING,
    RING.replace("(state b)", "(state bb)").replace("a -> b", "a -> bb")
        .replace("b -> c", "bb -> c").replace("b -> a", "bb -> a"),
    RING.replace("(state b)", "(state new)\n  (state b)"),  # every line below moves
    RING.replace("(ontime 500 b -> c t_slow)", "(ontime n b -> c t_slow)"),
    RING.replace("(ontime 500 b -> c t_slow)", ""),
    RING.replace("(on go x -> y)", "(on go y -> x)"),
    RING,
]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_encodes_as_the_whole_message(path: Path) -> None:
    program = parse(path.read_text(), path.name)
    encoder = ProgramEncoder()
    for version in (1, 2):  # the second time from the kept pieces
        assert encoder.message(program, version).text == encode(program_message(program,
                                                                                version))


def test_a_chain_of_edits_encodes_as_the_whole_message_at_every_version() -> None:
    encoder = ProgramEncoder(limit=10)  # small: it also forgets on the way
    for version, text in enumerate(EDITS, start=1):
        program = parse(text, "ring.lrp")
        message = encoder.message(program, version)
        assert message.text == encode(program_message(program, version))
        assert isinstance(message, Encoded) and encode(message) is message.text
        assert dict(message) == {"type": "program", "program_version": version}
        assert json.loads(message.text)["machines"][0]["path"] == "ring"


def test_a_chain_of_reparsed_edits_encodes_as_the_whole_message_at_every_version() -> None:
    """Re-parsed versions share the nodes an edit left alone (found by identity): a machine
    kept whole, states and transitions kept from a machine that changed, and a transition
    that kept its object but not its position."""
    from lrp.language.incremental import reparse

    encoder = ProgramEncoder()
    program = parse(RING, "ring.lrp")
    chain = [*EDITS[1:], RING.replace("(on go a -> b)\n", ""),  # every transition moves up
             RING.replace("(state x)", "(state xx)").replace("x -> y", "xx -> y"),  # inner
             RING]
    for version, text in enumerate(chain * 2, start=1):
        before = program
        program = reparse(program, text)
        shared = [s for s in program.machines[0].states if any(s is t for t in
                                                               before.machines[0].states)]
        assert shared or text == before.source  # the identity path is taken
        message = encoder.message(program, version)
        assert message.text == encode(program_message(program, version))
