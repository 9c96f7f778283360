"""lrp: Live Robot Programming for Python.

Nested state machines in a small s-expression language with Python actions, run by an
always-on interpreter that takes live edits. See the README and docs/ for the language.
"""

from .language import Diagnostic, LRPSyntaxError, Program, format_program, parse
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

__version__ = "0.1.0"

__all__ = [
    "Clock", "Diagnostic", "Interpreter", "LRPSyntaxError", "ManualClock", "MonotonicClock",
    "Notification", "NotificationKind", "Program", "Record", "StepRecord", "UpdateResult",
    "format_program", "parse", "__version__",
]
