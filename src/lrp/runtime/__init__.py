"""The LRP runtime: the always-on interpreter, its clocks, records and live updates.

It imports the language layer and the standard library only.
"""

from .clock import Clock, ManualClock, MonotonicClock
from .interpreter import Interpreter
from .records import Notification, NotificationKind, Record, StepRecord, UpdateResult

__all__ = [
    "Clock", "Interpreter", "ManualClock", "MonotonicClock", "Notification",
    "NotificationKind", "Record", "StepRecord", "UpdateResult",
]
