"""Records are values: immutable, compared and hashed by their fields, copied and pickled."""

from __future__ import annotations

import copy
import dataclasses
import json
import pickle

import pytest
from hypothesis import given
from hypothesis import strategies as st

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


def test_a_record_as_data_has_the_fields_that_are_set_in_a_fixed_order():
    assert list(Record("transition", 5.0, "m", "t-b", "a", "b").to_dict().items()) == [
        ("time", 5.0), ("kind", "transition"), ("instance", "m"), ("name", "t-b"),
        ("from", "a"), ("to", "b")]
    assert Record("breakpoint", 1.0, "m", name="m/a", message="entered m/a",
                  step=3).to_dict() == {"time": 1.0, "kind": "breakpoint", "instance": "m",
                                        "name": "m/a", "message": "entered m/a", "step": 3}


texts = st.text() | st.none()


@given(kind=st.text(), time=st.floats() | st.integers(), path=st.text(), name=texts,
       source=texts, target=texts, state=texts, message=texts,
       step=st.integers() | st.none() | st.booleans())
def test_a_records_json_text_is_what_json_makes_of_its_data(kind, time, path, name, source,
                                                            target, state, message, step):
    record = Record(kind, time, path, name, source, target, state, message, step)
    assert record.to_json() == json.dumps(record.to_dict(), default=repr)


def test_a_record_with_fields_of_other_types_still_gets_jsons_text():
    record = Record("enter", True, "m", state=3)  # type: ignore[arg-type]
    assert record.to_json() == '{"time": true, "kind": "enter", "instance": "m", "state": 3}'
