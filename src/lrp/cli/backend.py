"""The robot-backend seam of `lrp run`: what the interpreter talks to, and a robot-less one.

A backend supplies the names LRP blocks see (`bindings`), the clock the interpreter reads,
and a hook after each interpretation step that lets the world move on. The built-in
simulator (`lrp.cli.simulated`) is one; a bridge to a real robot would be another.
"""

from __future__ import annotations

from typing import Any, Protocol

from ..runtime import Clock, ManualClock, MonotonicClock


class RobotBackend(Protocol):
    """What `lrp run` drives. Lifecycle, in order, all on the runner's thread:

    1. construction: connect to the robot or build the world (may raise `BackendError`);
    2. `bindings()` and `clock`, read once when the interpreter is built;
    3. while running: `on_record(record)` with every `Record`, `Notification` and
       `UpdateResult` as it happens (from the start of the program on), and
       `after_step(dt_ms)` after every interpretation step, to move the world on by `dt_ms`
       of its time;
    4. `summary()`: the lines it adds to the final summary, as (key, value) pairs;
    5. `close()` exactly once at the end, also after Ctrl-C: write outputs, release devices.
    """

    clock: Clock

    def bindings(self) -> dict[str, Any]: ...

    def on_record(self, record: object) -> None: ...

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

    def bindings(self) -> dict[str, Any]:
        return {}

    def on_record(self, record: object) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        if self._manual is not None:
            self._manual.advance(dt_ms)

    def summary(self) -> list[tuple[str, str]]:
        return []

    def close(self) -> None:
        pass
