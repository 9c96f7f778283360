"""lrp: Live Robot Programming for Python.

Nested state machines in a small s-expression language with Python actions, run by an
always-on interpreter that takes live edits. See the README and docs/ for the language.
"""

from typing import TYPE_CHECKING, Any

from .language import Diagnostic, LRPSyntaxError, Program, format_program, parse

if TYPE_CHECKING:
    from .runtime import (
        Clock,
        Interpreter,
        ManualClock,
        MonotonicClock,
        Notification,
        NotificationKind,
        Record,
        StepRecord,
        UpdateResult,
    )

#: The runtime's names, imported on first use (PEP 562), so that commands that only parse
#: and check (``lrp check``, ``lrp --version``) start without importing the runtime.
_RUNTIME_NAMES = frozenset({
    "Clock", "Interpreter", "ManualClock", "MonotonicClock", "Notification",
    "NotificationKind", "Record", "StepRecord", "UpdateResult",
})


def __getattr__(name: str) -> Any:
    if name in _RUNTIME_NAMES:
        from . import runtime

        value = getattr(runtime, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'lrp' has no attribute {name!r}")


__version__ = "0.1.0"

__all__ = [
    "Clock", "Diagnostic", "Interpreter", "LRPSyntaxError", "ManualClock", "MonotonicClock",
    "Notification", "NotificationKind", "Program", "Record", "StepRecord", "UpdateResult",
    "format_program", "parse", "__version__",
]
