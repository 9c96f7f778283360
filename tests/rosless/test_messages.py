"""Dicts to messages and back (`lrp.ros.messages`), on genpy-shaped classes made here: the
same code serves ROS 1's generated classes (tested for real in tests/ros, as ROS 2's are)."""

from __future__ import annotations

import sys
import types

import pytest

from lrp.ros.messages import MessageError, build, resolve, to_dict, type_parts


def message(type_name: str, **fields: str) -> type:
    """A class shaped like genpy's: __slots__, _slot_types, _type, zero defaults."""
    defaults = {"float64": 0.0, "int32": 0, "bool": False, "string": ""}

    def init(self: object) -> None:
        for name, kind in fields.items():
            if kind.endswith("]"):
                size = kind[kind.index("[") + 1:-1]
                element = kind[:kind.index("[")]
                value = [defaults.get(element, 0) for _ in range(int(size))] if size else []
            else:
                value = defaults[kind] if kind in defaults else resolve(kind)()
            setattr(self, name, value)

    return type(type_name.split("/")[1], (), {
        "__slots__": tuple(fields), "_slot_types": list(fields.values()), "_type": type_name,
        "__init__": init})


@pytest.fixture(autouse=True)
def fake_msgs(monkeypatch):
    package = types.ModuleType("fake_msgs")
    module = types.ModuleType("fake_msgs.msg")
    package.msg = module  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "fake_msgs", package)
    monkeypatch.setitem(sys.modules, "fake_msgs.msg", module)
    module.Vector3 = message("fake_msgs/Vector3", x="float64", y="float64", z="float64")
    module.Twist = message("fake_msgs/Twist", linear="fake_msgs/Vector3",
                           angular="fake_msgs/Vector3")
    module.Path = message("fake_msgs/Path", name="string", points="fake_msgs/Vector3[]",
                          flags="bool[2]", counts="int32[]")


def test_keyword_fields_fill_a_fresh_message_the_rest_stays_zero():
    twist = build(resolve("fake_msgs/Twist"), None, {"linear": {"x": 0.2}})
    assert to_dict(twist) == {"linear": {"x": 0.2, "y": 0.0, "z": 0.0},
                              "angular": {"x": 0.0, "y": 0.0, "z": 0.0}}


def test_a_nested_dict_and_arrays_of_messages_and_of_numbers():
    path = build(resolve("fake_msgs/msg/Path"), {
        "name": "p", "points": [{"x": 1}, {"y": 2.5}], "flags": [True, False],
        "counts": [1, 2, 3]})
    assert [p.x for p in path.points] == [1.0, 0.0] and path.points[1].y == 2.5
    assert isinstance(path.points[0].x, float)
    assert to_dict(path)["counts"] == [1, 2, 3] and path.flags == [True, False]


def test_a_message_object_is_taken_as_it_is_and_fields_then_set_on_it():
    cls = resolve("fake_msgs/Twist")
    given = cls()
    assert build(cls, given, {"angular": {"z": 1}}) is given and given.angular.z == 1.0


@pytest.mark.parametrize(("data", "expected"), [
    ({"liner": {}}, "fake_msgs/Twist has no field 'liner' (did you mean 'linear'?) (fields: "
                    "linear: fake_msgs/Vector3, angular: fake_msgs/Vector3)"),
    ({"linear": {"x": "fast"}},
     "fake_msgs/Twist.linear (fake_msgs/Vector3).x: expected a number (float64), got 'fast'"),
    ({"linear": {"x": True}}, "expected a number (float64), got True"),
    ({"linear": 3}, "fake_msgs/Twist.linear: expected a dict of fake_msgs/Vector3 fields "
                    "(x, y, z), got 3"),
])
def test_wrong_names_and_types_name_the_type_and_the_valid_fields(data, expected):
    with pytest.raises(MessageError) as raised:
        build(resolve("fake_msgs/Twist"), data)
    assert str(raised.value).endswith(expected)


@pytest.mark.parametrize(("data", "expected"), [
    ({"flags": [True]}, "fake_msgs/Path.flags: expected exactly 2 items, got 1"),
    ({"counts": "123"}, "fake_msgs/Path.counts: expected a list of int32, got '123'"),
    ({"counts": [1.5]}, "fake_msgs/Path.counts[0]: expected an integer (int32), got 1.5"),
    ({"points": [{"w": 1}]}, "fake_msgs/Path.points[0] (fake_msgs/Vector3) has no field 'w'"),
    ({"name": 7}, "fake_msgs/Path.name: expected a string (string), got 7"),
])
def test_array_and_scalar_problems_say_where(data, expected):
    with pytest.raises(MessageError) as raised:
        build(resolve("fake_msgs/Path"), data)
    assert str(raised.value).startswith(expected)


@pytest.mark.parametrize(("name", "expected"), [
    ("fake_msgs/Twits", "unknown message type 'fake_msgs/Twits' (did you mean 'Twist'?) "
                        "(fake_msgs has: Path, Twist, Vector3)"),
    ("nothing_msgs/Twist", "unknown message type 'nothing_msgs/Twist': no package "
                           "'nothing_msgs' with messages is installed"),
    ("Twist", "bad message type 'Twist': expected 'package/Type' or 'package/msg/Type'"),
])
def test_unknown_types_are_clear(name, expected):
    with pytest.raises(MessageError) as raised:
        resolve(name)
    assert str(raised.value).startswith(expected)


def test_type_names_are_accepted_with_and_without_msg():
    assert type_parts("geometry_msgs/Twist") == type_parts("geometry_msgs/msg/Twist")
    assert type_parts("std_srvs/srv/SetBool", "srv") == ("std_srvs", "SetBool")
    with pytest.raises(MessageError):
        type_parts("a/srv/B")


def test_a_value_that_is_not_a_message_or_a_dict_is_refused():
    with pytest.raises(MessageError, match="expected a fake_msgs/Twist message or a dict"):
        build(resolve("fake_msgs/Twist"), [1, 2])
