"""Dicts to ROS messages and back, the same for ROS 2 (rosidl) and ROS 1 (genpy) classes.

Blocks write ``cmd.publish(linear={"x": 0.2})``: `build` makes a fresh message (every field
zero, as ROS does) and fills in the given fields, nested messages from dicts and arrays from
lists, checking each field's name and type. Problems raise `MessageError`, whose text names
the type, the field and, for a wrong name, the valid fields.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from ..language.check import did_you_mean

_BOOL = {"bool", "boolean"}
_INT = {"byte", "char", "octet", "int8", "uint8", "int16", "uint16", "int32", "uint32",
        "int64", "uint64"}
_FLOAT = {"float", "double", "float32", "float64"}
_STRING = {"string", "wstring"}
_TIME = {"time", "duration"}  # ROS 1 builtins, genpy.Time / genpy.Duration
_ARRAY = re.compile(r"^(?P<element>.+?)\[(?P<size><?=?\d*)\]$")
_SEQUENCE = re.compile(r"^sequence<(?P<element>[^,>]+)(?:,\s*(?P<size>\d+))?>$")


class MessageError(TypeError):
    """A message type, field name or field value is wrong; ``str()`` says which and where."""


def type_parts(name: str, kind: str = "msg") -> tuple[str, str]:
    """``pkg/Type`` or ``pkg/msg/Type`` as (package, Type); MessageError otherwise."""
    parts = name.split("/") if isinstance(name, str) else []
    if len(parts) == 3 and parts[1] == kind and all(parts):
        return parts[0], parts[2]
    if len(parts) == 2 and all(parts):
        return parts[0], parts[1]
    raise MessageError(f"bad {_KINDS.get(kind, kind)} type {name!r}: expected 'package/Type' "
                       f"or 'package/{kind}/Type', e.g. 'geometry_msgs/Twist'")


_KINDS = {"msg": "message", "srv": "service", "action": "action"}


def resolve(name: str, kind: str = "msg") -> Any:
    """The generated class of message (service, action) type `name`."""
    package, type_name = type_parts(name, kind)
    what = _KINDS.get(kind, kind)
    try:
        module = importlib.import_module(f"{package}.{kind}")
    except ImportError:
        if kind == "action" and _has_module(f"{package}.msg"):  # ROS 1: pkg/msg/TypeAction
            return resolve(f"{package}/{type_name.removesuffix('Action')}Action")
        raise MessageError(f"unknown {what} type '{name}': no package '{package}' with "
                           f"{what}s is installed") from None
    found = getattr(module, type_name, None)
    if not isinstance(found, type):
        known = sorted(n for n, v in vars(module).items() if isinstance(v, type)
                       and not n.startswith("_") and _looks_like(v, kind))
        raise MessageError(f"unknown {what} type '{name}'{did_you_mean(type_name, known)} "
                           f"({package} has: {', '.join(known) or 'none'})")
    return found


def _has_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ImportError:
        return False


def goal_class(action: type) -> Any:
    """The Goal message class of an action class: ROS 2's ``.Goal``, ROS 1's ``pkg/TypeGoal``."""
    goal = getattr(action, "Goal", None)
    if goal is None:
        package, name = str(getattr(action, "_type", "")).split("/")
        goal = resolve(f"{package}/{name.removesuffix('Action')}Goal")
    return goal


def wait_timeout(cls: type, fields: dict[str, Any], default: float) -> float:
    """Take ``timeout`` out of `fields` unless `cls` has a field of that name (then it is
    the field's value): the seconds a call waits, `default` if not given."""
    if "timeout" not in fields or "timeout" in field_types(cls):
        return float(default)
    return float(fields.pop("timeout"))


def _looks_like(cls: type, kind: str) -> bool:
    if kind == "msg":
        return bool(field_types(cls)) or hasattr(cls, "_type") or hasattr(cls, "SLOT_TYPES")
    return hasattr(cls, "Request") or hasattr(cls, "_request_class") or hasattr(cls, "Goal")


def field_types(cls: type) -> dict[str, str]:
    """Field name -> type string, for a ROS 2 or a ROS 1 message class."""
    getter = getattr(cls, "get_fields_and_field_types", None)
    if getter is not None:
        return dict(getter())
    slots = getattr(cls, "__slots__", ())
    types = getattr(cls, "_slot_types", None)
    if types is not None:
        return dict(zip(slots, types, strict=True))
    if _type_name(cls) in _TIME:
        return {"secs": "int32", "nsecs": "int32"}
    return {}


def _type_name(cls: type) -> str:
    explicit = getattr(cls, "_type", None)
    if isinstance(explicit, str):
        return explicit
    module = cls.__module__.split(".")
    if module[0] == "genpy":
        return "time" if cls.__name__ == "Time" else "duration"
    return f"{module[0]}/{cls.__name__}"


def type_name(message: object) -> str:
    """``pkg/Type`` of a message object or class."""
    return _type_name(message if isinstance(message, type) else type(message))


def build(cls: type, message: object = None, fields: Mapping[str, Any] | None = None) -> Any:
    """A message of class `cls`: `message` itself (an instance or a dict), then `fields`."""
    name = type_name(cls)
    if message is None:
        result = cls()
    elif isinstance(message, cls):
        result = message
    elif isinstance(message, Mapping):
        result = fill(cls(), message, name)
    else:
        raise MessageError(f"{name}: expected a {name} message or a dict of its fields "
                           f"({', '.join(field_types(cls))}), got {_show(message)}")
    if fields:
        fill(result, fields, name)
    return result


def fill(message: Any, data: Mapping[str, Any], where: str) -> Any:
    """Set the fields of `message` named in `data`; `where` names it in errors."""
    types = field_types(type(message))
    for key, value in data.items():
        if key not in types:
            raise MessageError(
                f"{where} has no field {key!r}{did_you_mean(str(key), list(types))} "
                f"(fields: {', '.join(f'{n}: {t}' for n, t in types.items()) or 'none'})"
            )
        converted = convert(getattr(message, key), types[key], value, f"{where}.{key}")
        setattr(message, key, converted)
    return message


def convert(current: Any, field_type: str, value: Any, where: str) -> Any:
    """`value` as a value of a field of type `field_type` whose present value is `current`."""
    array = _ARRAY.match(field_type) or _SEQUENCE.match(field_type)
    if array is not None:
        return _array(current, array.group("element"), array.group("size"), value, where)
    base = field_type.split("<=")[0]
    if base in _BOOL:
        if isinstance(value, bool):
            return value
        raise MessageError(f"{where}: expected a bool ({field_type}), got {_show(value)}")
    if base in _INT:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise MessageError(f"{where}: expected an integer ({field_type}), got {_show(value)}")
    if base in _FLOAT:
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value)
        raise MessageError(f"{where}: expected a number ({field_type}), got {_show(value)}")
    if base in _STRING:
        if isinstance(value, str):
            return value
        raise MessageError(f"{where}: expected a string ({field_type}), got {_show(value)}")
    if base in _TIME and isinstance(value, int | float) and not isinstance(value, bool):
        secs = math.floor(value)
        return type(current)(int(secs), int(round((value - secs) * 1e9)))
    cls = type(current) if current is not None else resolve(_nested_name(base))
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return fill(cls(), value, f"{where} ({type_name(cls)})")
    raise MessageError(f"{where}: expected a dict of {type_name(cls)} fields "
                       f"({', '.join(field_types(cls))}), got {_show(value)}")


def _nested_name(base: str) -> str:
    if base == "Header":  # ROS 1 shorthand
        return "std_msgs/Header"
    return base


def _array(current: Any, element: str, size: str | None, value: Any, where: str) -> Any:
    array_like = isinstance(value, Sequence) or hasattr(value, "tolist")
    if isinstance(value, str | bytes | Mapping) or not array_like:
        raise MessageError(f"{where}: expected a list of {element}, got {_show(value)}")
    items = list(value)
    if size and not size.startswith("<") and len(items) != int(size.lstrip("=")):
        raise MessageError(f"{where}: expected exactly {size} items, got {len(items)}")
    if size and size.startswith("<=") and len(items) > int(size[2:]):
        raise MessageError(f"{where}: expected at most {size[2:]} items, got {len(items)}")
    element_base = element.split("<=")[0]
    if element_base in _BOOL | _INT | _FLOAT | _STRING:
        return [convert(None, element, item, f"{where}[{i}]") for i, item in enumerate(items)]
    cls = resolve(_nested_name(element_base))
    return [convert(cls(), element, item, f"{where}[{i}]") for i, item in enumerate(items)]


def to_dict(message: Any) -> Any:
    """A message as plain data: dicts of fields, lists for arrays, numbers and strings."""
    types = field_types(type(message))
    if types:
        return {name: to_dict(getattr(message, name)) for name in types}
    if hasattr(message, "tolist"):
        return message.tolist()
    if isinstance(message, list | tuple):
        return [to_dict(item) for item in message]
    return message


def _show(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
