"""The robot-backend seam: what a run of the interpreter talks to, and a robot-less backend.

A backend supplies the names LRP blocks see (`bindings`), the clock the interpreter reads,
and a hook after each interpretation step that lets the world move on. The built-in
simulator, the ROS bridges (`lrp.ros`) and the bare interpreter are interchangeable behind
it; the command line picks one by name from its registry (`lrp.cli.backends`).
"""

from __future__ import annotations

from typing import Any, Protocol, TypeAlias

from .clock import Clock, ManualClock, MonotonicClock
from .records import Notification, Record, UpdateResult

#: Everything the interpreter tells its subscribers, in the order it happens.
RunEvent: TypeAlias = Record | Notification | UpdateResult


class RobotBackend(Protocol):
    """What a run drives. Lifecycle, in order, all on the thread that runs the interpreter
    (as py_trees does for its behaviours, connecting is separate from construction):

    1. construction: cheap and offline, only checks its arguments (may raise `BackendError`);
    2. `setup()`: connect to the robot, start a node, build the world; may raise
       `BackendError` with one line saying what is missing (then `close()` still follows);
    3. `bindings()` and `clock`, read once when the interpreter is built (after `setup`);
    4. while running: `on_record(event)` with every `RunEvent` as it happens (from the start
       of the program on), and `after_step(dt_ms)` after every interpretation step, to move
       the world on by `dt_ms` of its time (in a run nothing paces, with the interpreter's
       lock held, as `on_record` is: neither may wait for another thread that calls the
       interpreter);
    5. `summary()`: the lines it adds to the final summary, as (key, value) pairs;
    6. `close()` exactly once at the end, also after Ctrl-C or a failed `setup()`: write
       outputs, release devices. It must work whatever `setup()` got done.
    """

    @property
    def clock(self) -> Clock:
        """The interpreter's clock (read after `setup`)."""
        ...

    def setup(self) -> None: ...

    def bindings(self) -> dict[str, Any]: ...

    def on_record(self, event: RunEvent) -> None: ...

    def after_step(self, dt_ms: float) -> None: ...

    def summary(self) -> list[tuple[str, str]]: ...

    def close(self) -> None: ...


class BackendError(Exception):
    """A backend could not start or finish (e.g. a bad world file); ``str()`` is one line."""


class HeadlessBackend:
    """No robot (the paper's bare interpreter): no bindings, a real or a manual clock.

    With the manual clock each step advances interpreter time by `dt_ms`, so runs take no
    real time and are reproducible.
    """

    def __init__(self, manual: bool = False) -> None:
        self._manual = ManualClock() if manual else None
        self.clock: Clock = self._manual if self._manual is not None else MonotonicClock()

    def setup(self) -> None:
        pass

    def bindings(self) -> dict[str, Any]:
        return {}

    def on_record(self, event: RunEvent) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        if self._manual is not None:
            self._manual.advance(dt_ms)

    def summary(self) -> list[tuple[str, str]]:
        return []

    def close(self) -> None:
        pass
