"""What the interpreter makes of the values blocks give back (R9, E3, E4).

An event occurs only for a boolean true, an `ontime` needs a non-negative number of ms, and
any object a block produces may end up in a message: rendering it must never raise, because
a user's broken ``__repr__`` or ``__str__`` must not stop the interpreter.
"""

from __future__ import annotations

import decimal
import math
import numbers
import reprlib
from typing import cast


def is_boolean(value: object) -> bool:
    """Python `bool` or a numpy boolean (checked without importing numpy)."""
    kind = type(value)
    if kind is bool:
        return True
    return getattr(kind, "__module__", None) == "numpy" and kind.__name__ in ("bool_", "bool")


def timeout_ms(value: object) -> float | None:
    """`value` as a timeout in ms: a finite or infinite non-negative real number that is not
    a boolean (numpy numbers and `Decimal` count); None for anything else (strings, bytes,
    NaN, ...)."""
    if isinstance(value, float) and type(value) is float:  # the usual cases first
        return value if value >= 0 else None  # NaN too
    if isinstance(value, int) and type(value) is int:
        try:
            return float(value) if value >= 0 else None
        except OverflowError:  # too large for a float
            return None
    if isinstance(value, bool) or is_boolean(value):
        return None
    if not isinstance(value, numbers.Real | decimal.Decimal):
        return None
    try:
        number = float(value)
    except Exception:  # a user-defined Real may fail in any way
        return None
    if math.isnan(number) or number < 0:
        return None
    return number


class _BoundedRepr(reprlib.Repr):
    """`reprlib.Repr` (bounded for containers), saying so when an object's repr() raises."""

    def repr_instance(self, x: object, level: int) -> str:
        try:
            text = repr(x)
        except Exception as error:
            return _broken_repr(x, error)
        return text if len(text) <= self.maxother else text[: self.maxother - 3] + "..."


_REPR = _BoundedRepr()
_REPR.maxlevel = 3
_REPR.maxstring = _REPR.maxother = 200


def short_repr(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to `limit` characters; never raises, and bounded in the work it
    does for big or recursive containers (the standard library's `reprlib`)."""
    try:
        text = _REPR.repr(value)
    except Exception as error:
        text = _broken_repr(value, error)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _broken_repr(value: object, error: Exception) -> str:
    return f"<{_type_name(value)} object; its repr() raised {_type_name(error)}>"


def _type_name(value: object) -> str:
    name = getattr(type(value), "__name__", None)
    return name if isinstance(name, str) else "?"


MAX_JSON_ITEMS = 1000  # nodes rendered per value; the rest is elided
MAX_JSON_DEPTH = 3
MAX_JSON_STRING = 10_000
MAX_JSON_INT_BITS = 1024  # larger ints are rendered as text (JSON readers lose them anyway)


def json_value(value: object) -> object:
    """A JSON-serialisable rendering of any Python value, bounded in size: JSON scalars as
    themselves, lists, tuples and dicts up to `MAX_JSON_DEPTH` levels and `MAX_JSON_ITEMS`
    nodes, numpy scalars as numbers, anything else (and anything whose rendering fails) as a
    `short_repr`. Never raises; ``json.dumps`` of the result never fails."""
    budget = [MAX_JSON_ITEMS]
    try:
        return _json(value, 0, budget)
    except Exception:
        return short_repr(value, 200)


def _json(value: object, depth: int, budget: list[int]) -> object:
    budget[0] -= 1
    kind = type(value)  # type(), not isinstance(): a hostile __class__ cannot interfere
    if value is None or kind is bool:
        return value
    if issubclass(kind, int) and not issubclass(kind, bool):
        number = int.__int__(cast(int, value))
        if number.bit_length() <= MAX_JSON_INT_BITS:
            return number
        digits = int(number.bit_length() * math.log10(2)) + 1
        return f"<int of about {digits} digits>"
    if issubclass(kind, float):
        real = float.__float__(cast(float, value))
        return real if math.isfinite(real) else repr(real)
    if issubclass(kind, str):
        text = str.__str__(cast(str, value))
        return text if len(text) <= MAX_JSON_STRING else text[: MAX_JSON_STRING - 3] + "..."
    if depth < MAX_JSON_DEPTH and issubclass(kind, list | tuple):
        items: list[object] = []
        # The base class's iteration, not an override.
        members = list.__iter__(cast("list[object]", value)) if issubclass(kind, list) \
            else tuple.__iter__(cast("tuple[object, ...]", value))
        for item in members:
            if budget[0] <= 0:
                items.append("...")
                break
            items.append(_json(item, depth + 1, budget))
        return items
    if depth < MAX_JSON_DEPTH and issubclass(kind, dict):
        entries: dict[str, object] = {}
        for key, item in dict.items(cast("dict[object, object]", value)):
            if budget[0] <= 0:
                entries["..."] = "..."
                break
            entries[_json_key(key)] = _json(item, depth + 1, budget)
        return entries
    if getattr(kind, "__module__", None) == "numpy":  # numpy scalars, one-element arrays
        try:
            return _json(value.item(), depth + 1, budget)  # type: ignore[attr-defined]
        except Exception:
            pass
    return short_repr(value, 200)


def _json_key(key: object) -> str:
    if type(key) is str:
        return key
    rendered = _json(key, MAX_JSON_DEPTH, [1])
    return rendered if isinstance(rendered, str) else str(rendered)


def expected_program(call: str, value: object) -> str:
    """The message for a `call` given something that is not a program."""
    return (f"{call} expects the program's text (a str) or a parsed lrp.Program, "
            f"got {_type_name(value)}")


def describe_exception(error: BaseException) -> str:
    """``ZeroDivisionError: division by zero``; never raises, even for a broken ``__str__``."""
    try:
        text = str(error)
    except Exception:
        text = "<exception text unavailable: its str() raised>"
    name = type(error).__name__
    return f"{name}: {text}" if text else name
