"""Nodes moved lazily to other lines read, compare and pickle as the nodes a parse gives."""

from __future__ import annotations

import copy
import pickle
import threading

import lrp
from lrp.language.positions import origin, same_node, shifted
from lrp.language.syntax import transition_texts

TEXT = """(machine m
  (var n := [0])
  (event go [n > 1])
  (state a (onentry [n = 1]) (running [n += 1]) (onexit [n = 0])
    (machine k (state x) (on [n > 3] x -> x)))
  (on go a -> a t))
(spawn m a)
"""


def moved_text(lines: int) -> str:
    return "\n" * lines + TEXT


def test_a_shifted_node_reads_every_field_as_a_parse_of_the_moved_text():
    node = lrp.parse(TEXT).machines[0]
    expected = lrp.parse(moved_text(3)).machines[0]
    moved = shifted(node, 3)
    assert repr(moved) == repr(expected)  # every field, spans included
    assert moved == node == expected
    block = moved.states[0].running
    assert block is not None and expected.states[0].running is not None
    assert block.code.body is not None and expected.states[0].running.code.body is not None
    assert (block.code.body.co_firstlineno, list(block.code.body.co_positions())) == (
        expected.states[0].running.code.body.co_firstlineno,
        list(expected.states[0].running.code.body.co_positions()))


def test_moving_a_moved_node_moves_its_origin_so_no_chain_builds_up():
    node = lrp.parse(TEXT).machines[0]
    twice = shifted(shifted(node, 2), 5)
    assert origin(twice) is node and origin(twice.states[0]) is node.states[0]
    assert repr(twice) == repr(lrp.parse(moved_text(7)).machines[0])
    assert shifted(shifted(node, 2), -2) is node
    assert same_node(shifted(node, 2), twice) and not same_node(node, node.states[0])


def test_a_shifted_node_copies_pickles_and_hashes_as_its_parse():
    moved = shifted(lrp.parse(TEXT).machines[0], 4)
    expected = lrp.parse(moved_text(4)).machines[0]
    assert repr(copy.deepcopy(moved)) == repr(expected) and hash(moved) == hash(expected)
    transition = moved.transitions[0]  # code objects do not pickle: a node without blocks
    assert repr(pickle.loads(pickle.dumps(transition))) == repr(expected.transitions[0])


def test_threads_reading_a_moved_field_at_once_get_one_object():
    moved = shifted(lrp.parse(TEXT).machines[0].states[0], 9)
    seen: list[object] = []
    barrier = threading.Barrier(4)

    def read() -> None:
        barrier.wait()
        seen.append(moved.running.code)  # type: ignore[union-attr]

    threads = [threading.Thread(target=read) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len({id(code) for code in seen}) == 1


def test_a_missing_attribute_is_still_an_attribute_error():
    node = lrp.parse(TEXT).machines[0]
    for candidate in (node, shifted(node, 1)):
        assert not hasattr(candidate, "nonsense")


def test_a_transition_text_is_computed_once_for_its_origin_and_its_moved_copies():
    node = lrp.parse(TEXT).machines[0]
    text = node.transitions[0].text()
    moved = shifted(node, 6).transitions[0]
    assert moved.text() is text == "(on go a -> a t)"
    unpickled = pickle.loads(pickle.dumps(node.transitions[0]))  # no memo, no shift: computed
    assert unpickled.text() == text
    assert transition_texts((moved, unpickled, node.transitions[0])) == [text] * 3


def test_a_moved_state_makes_its_blocks_only_when_they_are_read():
    state = lrp.parse(TEXT).machines[0].states[0]
    moved = shifted(state, 2)
    slot = type(state).__dict__["running"]
    try:
        slot.__get__(moved)
    except AttributeError:
        pass
    else:
        raise AssertionError("the running block was moved before it was read")
    assert moved.running is moved.running and moved.running.span.line == state.running.span.line + 2
    assert moved == state and moved.onentry[0].span.line == state.onentry[0].span.line + 2
