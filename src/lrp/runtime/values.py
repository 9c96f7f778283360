"""What the interpreter makes of the values blocks give back (R9, E3, E4).

An event occurs only for a boolean true, an `ontime` needs a non-negative number of ms, and
any object a block produces may end up in a message: rendering it must never raise, because
a user's broken ``__repr__`` or ``__str__`` must not stop the interpreter.
"""

from __future__ import annotations

import math
import numbers


def is_boolean(value: object) -> bool:
    """Python `bool` or a numpy boolean (checked without importing numpy)."""
    kind = type(value)
    if kind is bool:
        return True
    return getattr(kind, "__module__", None) == "numpy" and kind.__name__ in ("bool_", "bool")


def timeout_ms(value: object) -> float | None:
    """`value` as a timeout in ms: a finite or infinite non-negative real number that is not
    a boolean (numpy numbers count); None for anything else (strings, bytes, NaN, ...)."""
    if isinstance(value, bool) or is_boolean(value) or not isinstance(value, numbers.Real):
        return None
    try:
        number = float(value)
    except Exception:  # a user-defined Real may fail in any way
        return None
    if math.isnan(number) or number < 0:
        return None
    return number


def short_repr(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to `limit` characters; never raises."""
    try:
        text = repr(value)
    except Exception as error:
        text = f"<{type(value).__name__} object; its repr() raised {type(error).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def describe_exception(error: BaseException) -> str:
    """``ZeroDivisionError: division by zero``; never raises, even for a broken ``__str__``."""
    try:
        text = str(error)
    except Exception:
        text = "<exception text unavailable: its str() raised>"
    name = type(error).__name__
    return f"{name}: {text}" if text else name
