"""``lrp run --record run.mcap``: the backend of the run, wrapped so the recording sees every
sensor read and motor command, each step's end, and the program's versions.

On the simulator the devices are rebuilt on a `RecordingPort` in front of the simulation;
on ROS (``--ros2``, ``--ros1``) a `RosTap` on the ``ros`` object writes every message the
program reads from a subscribed topic and every message it publishes; without a robot there
is nothing to read, and only the run itself is recorded.
"""

from __future__ import annotations

from typing import IO, Any

from ..runtime import Interpreter
from ..runtime.backend import BackendError, RobotBackend, RunEvent
from ..runtime.clock import Clock, ManualClock
from .guard import describe_os_error


class RecordedBackend:
    """Delegates to `inner`; records into `path` (opened by `setup`)."""

    def __init__(self, inner: RobotBackend, path: str) -> None:
        self.inner = inner
        self.path = path
        self._stream: IO[bytes] | None = None
        self.recorder: Any = None
        self.problem: str | None = None
        self._interpreter: Interpreter | None = None
        self._tap: Any = None
        self._clock: Any = None  # a ClockTap on a clock that moves by itself
        self._paused_before = False

    @property
    def clock(self) -> Clock:
        if self._clock is not None:
            return self._clock  # type: ignore[no-any-return]
        return self.inner.clock

    def setup(self) -> None:
        from ..recording import Recorder

        self.inner.setup()
        try:
            self._stream = open(self.path, "wb")  # noqa: SIM115 (closed in close())
        except OSError as error:
            raise BackendError(f"error: cannot write recording '{self.path}': "
                               f"{describe_os_error(error)}") from None
        self.recorder = Recorder(self._stream, robot=hasattr(self.inner, "simulation"))
        if not isinstance(self.inner.clock, ManualClock) and not self.recorder.robot:
            # ROS time, real time: time passes inside steps and between them by itself, not
            # only by lrp.sleep (as on a manual clock or the simulator's)
            from ..recording.clock_tap import ClockTap

            self._clock = ClockTap(self.inner.clock)
        ros = getattr(self.inner, "ros", None)
        if ros is not None:  # a ROS node: record its topics
            from ..recording.ros_topics import RosTap

            self._tap = ros.tap = RosTap(self.recorder, ros.graph_name, self._guarded)

    def bindings(self) -> dict[str, Any]:
        from ..recording import RecordingPort
        from ..runtime.devices import make_bindings

        simulation = getattr(self.inner, "simulation", None)
        if simulation is None or self.recorder is None:
            return self.inner.bindings()
        return make_bindings(RecordingPort(simulation, self.recorder))

    def attach(self, interpreter: Interpreter) -> None:
        attach = getattr(self.inner, "attach", None)  # the ROS backend closes handles
        if attach is not None:
            attach(interpreter)

    def started(self, interpreter: Interpreter) -> None:
        self._interpreter = interpreter
        tap = self._clock
        if self.recorder is not None:
            start = None
            if tap is not None:  # the readings the interpreter took as it started
                start = tap.segment(interpreter.time, interpreter.paused)
            self.recorder.started(interpreter, start)
            if tap is not None:
                self.recorder.now = lambda: tap.quietly(interpreter.time)
        if self._tap is not None:
            inner: Any = self.inner
            self._tap.started(inner.version, inner.node_path, inner.clock.origin_s)

    def on_record(self, event: RunEvent) -> None:
        self.inner.on_record(event)
        if self.recorder is not None:
            self._guarded(self.recorder, event)

    def before_step(self) -> None:
        """A step begins (the runner says so): its start, and its clock readings."""
        it, tap = self._interpreter, self._clock
        if it is None or self.recorder is None:
            return
        self._paused_before = it.paused
        if tap is not None:
            self.recorder.step_start = tap.quietly(it.time)
            tap.open()

    def after_step(self, dt_ms: float) -> None:
        it, tap = self._interpreter, self._clock
        reads = None
        if it is not None and tap is not None:
            reads = tap.segment(it.time, it.paused, skip_first=self._paused_before)
            end = tap.quietly(it.time)
        else:
            end = it.time() if it is not None else 0.0
        simulation = getattr(self.inner, "simulation", None)
        pose = simulation.pose if simulation is not None else None
        self.inner.after_step(dt_ms)
        if it is not None and self.recorder is not None:
            self._guarded(self.recorder.after_step, it, end, pose, reads)

    def _guarded(self, action: Any, *args: Any) -> None:
        """A full disk stops the recording, not the robot."""
        if self.recorder is None or self.recorder.closed:
            return
        try:
            action(*args)
        except OSError as error:
            self.problem = (f"error: cannot write recording '{self.path}': "
                            f"{describe_os_error(error)}; the recording stopped there")
            self.recorder.closed = True

    def summary(self) -> list[tuple[str, str]]:
        return [*self.inner.summary(), ("recording", self.path)]

    def close(self) -> None:
        try:
            if self.recorder is not None and not self.recorder.closed:
                self._guarded(self.recorder.close)
            if self._stream is not None:
                try:
                    self._stream.close()
                except OSError as error:
                    self.problem = self.problem or (
                        f"error: cannot write recording '{self.path}': "
                        f"{describe_os_error(error)}")
        finally:
            self.inner.close()
        if self.problem is not None:
            raise BackendError(self.problem)
