"""Records are values: immutable, compared and hashed by their fields, copied and pickled."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import pytest

from lrp.runtime.records import Record


def test_a_record_is_immutable_and_equal_to_one_with_the_same_fields():
    record = Record("enter", 10.0, "m", state="a")
    assert record == Record("enter", 10.0, "m", state="a")
    assert hash(record) == hash(Record("enter", 10.0, "m", state="a"))
    assert record != Record("enter", 10.0, "m", state="b")
    assert record != ("enter", 10.0, "m", None, None, None, "a", None, None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        record.state = "b"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        del record.kind


def test_a_record_shows_every_field_and_survives_copies_and_pickles():
    record = Record("transition", 5.0, "m", "t-b", "a", "b")
    assert repr(record) == ("Record(kind='transition', time=5.0, path='m', name='t-b', "
                            "source='a', target='b', state=None, message=None, step=None)")
    for same in (copy.copy(record), copy.deepcopy(record),
                 pickle.loads(pickle.dumps(record))):
        assert same == record and type(same) is Record


def test_records_match_by_field_name_and_position():
    match Record("exit", 1.0, "m", state="a"):
        case Record("exit", _, "m", state=state):
            assert state == "a"
        case _:
            pytest.fail("no match")
