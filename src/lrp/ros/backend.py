"""`lrp run --ros2` / `--ros1`: the interpreter as a ROS node, behind `RobotBackend`.

Blocks see ``ros`` (`lrp.ros.api.Ros`) and a ``print`` that writes to the ROS log. The
interpreter's clock is the node's ROS clock (the /clock topic under ``use_sim_time``). A
handle that no variable holds any more (after a live edit or a restart) is closed; the node
lives until the run ends.
"""

from __future__ import annotations

import time
from typing import Any

from ..runtime import Interpreter
from ..runtime.backend import BackendError, RunEvent
from .api import Handle, Ros


class RosClock:
    """The node's ROS time in ms since the run started: wall time, or under use_sim_time
    the /clock time (so ``--duration`` and ontime count simulated time)."""

    def __init__(self, transport: Any, simulated: bool) -> None:
        self._transport = transport
        self.simulated = simulated
        self._origin = transport.now_seconds()

    @property
    def origin_s(self) -> float:
        """ROS time (s) at the run's time 0."""
        return float(self._origin)

    def now(self) -> float:
        return float(self._transport.now_seconds() - self._origin) * 1000.0

    def sleep(self, ms: float) -> None:
        if ms <= 0:
            return
        if not self.simulated:
            time.sleep(ms / 1000.0)
            return
        target = self.now() + ms
        while self.now() < target:
            time.sleep(0.0005)


class RosPacer:
    """One interpretation step per `delay_ms` of ROS time. On wall time it returns the wait
    (the runner waits); under use_sim_time it waits itself until /clock has moved on, since
    how fast simulated time runs is up to the simulator."""

    def __init__(self, backend: RosBackend, delay_ms: float) -> None:
        self.backend = backend
        self.delay_ms = delay_ms
        self._next: float | None = None

    def pace(self, now_ms: float) -> float:
        clock = self.backend.clock
        if self._next is None or now_ms - self._next > 1000.0:
            self._next = now_ms
        self._next += self.delay_ms
        if not clock.simulated:
            return max(0.0, (self._next - now_ms) / 1000.0)
        while clock.now() < self._next:
            time.sleep(0.0005)
        return 0.0


class RosBackend:
    """A ROS 2 (`version` 2) or ROS 1 node for one interpreter."""

    def __init__(self, version: int, *, node_name: str = "lrp", namespace: str = "",
                 ros_args: tuple[str, ...] = (), use_sim_time: bool = False) -> None:
        if version not in (1, 2):
            raise BackendError(f"error: no ROS version {version}: use --ros2 or --ros1")
        self.version = version
        self.node_name = node_name
        self.namespace = namespace
        self.ros_args = ros_args
        self.use_sim_time = use_sim_time
        self.transport: Any = None
        self.ros: Ros | None = None
        self._clock: RosClock | None = None
        self._open_at_end = 0

    def setup(self) -> None:
        if self.version == 2:
            from .ros2 import Ros2Node

            self.transport = Ros2Node(self.node_name, self.namespace, self.ros_args,
                                      self.use_sim_time)
        else:
            from .ros1 import Ros1Node

            self.transport = Ros1Node(self.node_name, self.namespace, self.ros_args,
                                      self.use_sim_time)
        self.transport.setup()
        if self.use_sim_time and not self.transport.wait_for_clock():
            self.transport.log("warn", "use_sim_time: no /clock yet; time stands at 0")
        self.ros = Ros(self.transport)
        self._clock = RosClock(self.transport, self.use_sim_time)

    @property
    def clock(self) -> RosClock:
        if self._clock is None:
            raise RuntimeError("RosBackend.setup() has not been called")
        return self._clock

    @property
    def node_path(self) -> str:
        """The node's full name, e.g. ``/robot0/lrp``."""
        if self.namespace:
            return f"/{self.namespace.strip('/')}/{self.node_name}"
        return f"/{self.node_name}"

    def bindings(self) -> dict[str, Any]:
        assert self.ros is not None
        return {"ros": self.ros, "print": self.ros.print}

    def attach(self, interpreter: Interpreter) -> None:
        """Close every handle that an edit or a restart drops from the variables."""
        interpreter.on_release((Handle,), lambda handle: handle.close(), opaque=(Ros,))

    def on_record(self, event: RunEvent) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        pass

    def summary(self) -> list[tuple[str, str]]:
        if self.ros is None:
            return []
        return [(f"ROS {self.version} node", self.node_path),
                ("ROS handles at the end", str(self._open_at_end))]

    def close(self) -> None:
        if self.ros is not None:
            self._open_at_end = len(self.ros.handles)
            self.ros.close_all()
        if self.transport is not None:
            self.transport.close()
