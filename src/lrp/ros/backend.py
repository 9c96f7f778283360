"""`lrp run --ros2` / `--ros1`: the interpreter as a ROS node, behind `RobotBackend`.

Blocks see ``ros`` (`lrp.ros.api.Ros`) and a ``print`` that writes to the ROS log. The
interpreter's clock is the node's ROS clock (the /clock topic under ``use_sim_time``). A
handle that no variable holds any more (after a live edit or a restart) is closed; the node
lives until the run ends.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from ..runtime import Interpreter
from ..runtime.backend import BackendError, RunEvent
from .api import Handle, Ros

#: Under use_sim_time: how long (wall s) /clock may stand still while the run waits for it
#: before lrp warns that it is waiting (once each time it stands still).
STALL_WARN_S = 5.0
#: How often (wall s) a wait for simulated time looks at the clock again.
POLL_S = 0.0005


class RosClock:
    """The node's ROS time in ms since the run started: wall time, or under use_sim_time
    the /clock time (so ``--duration`` and ontime count simulated time). Under use_sim_time
    with no /clock yet, the run's time 0 is the first /clock time heard."""

    def __init__(self, transport: Any, simulated: bool, *,
                 wall: Callable[[], float] = time.monotonic,
                 pause: Callable[[float], None] = time.sleep) -> None:
        self._transport = transport
        self.simulated = simulated
        self._wall = wall
        self._pause = pause
        origin = float(transport.now_seconds())
        self._origin: float | None = origin if origin or not simulated else None
        self.stalls = 0  # how many times /clock stood still long enough to warn

    @property
    def origin_s(self) -> float:
        """ROS time (s) at the run's time 0 (0 while no /clock has come under use_sim_time)."""
        return self._origin or 0.0

    def now(self) -> float:
        seconds = float(self._transport.now_seconds())
        origin = self._origin
        if origin is None:  # use_sim_time, and no /clock had come at the start
            if not seconds:
                return 0.0
            self._origin = origin = seconds
        return (seconds - origin) * 1000.0

    def sleep(self, ms: float) -> None:
        if ms <= 0:
            return
        if not self.simulated:
            time.sleep(ms / 1000.0)
            return
        self.wait_until(self.now() + ms)

    def wait_until(self, target_ms: float) -> None:
        """Under use_sim_time: wait (wall time) until the run's time reaches `target_ms`.
        /clock standing still for `STALL_WARN_S` of wall time is logged as a warning, and
        its moving on again too; a transport whose node stopped hearing anything (ROS 2: its
        spin thread died) raises `BackendError`, since the time would never move again.
        Ctrl-C and SIGTERM stop it as any other wait of the run."""
        now = self.now()
        if now >= target_ms:
            return
        transport = self._transport
        seen, since, warned = now, self._wall(), False
        while now < target_ms:
            check_transport(transport)
            self._pause(POLL_S)
            now = self.now()
            if now != seen:
                if warned:
                    self._transport.log("info", f"use_sim_time: /clock moves again "
                                                f"(at {now / 1000.0:.3f} s)")
                    warned = False
                seen, since = now, self._wall()
            elif not warned and self._wall() - since >= STALL_WARN_S:
                warned = True
                self.stalls += 1
                self._transport.log("warn", self._stalled_text(now))

    def _stalled_text(self, now: float) -> str:
        where = f"at {now / 1000.0:.3f} s" if self._origin is not None \
            else "no /clock message has come yet"
        return (f"use_sim_time: /clock has not moved for {STALL_WARN_S:g} s of wall time "
                f"({where}): waiting for it (is the simulator running and publishing "
                "/clock?); simulated time, --duration and ontime stand still meanwhile; "
                "Ctrl-C or SIGTERM stops the run")


def check_transport(transport: Any) -> None:
    """Raise `BackendError` when `transport` says its node hears nothing any more (ROS 2:
    its spin thread died; a transport without `failure()` never does): the run ends, and
    says why."""
    failure = getattr(transport, "failure", None)
    if failure is not None:
        problem = failure()
        if problem is not None:
            raise BackendError(problem)


class RosPacer:
    """One interpretation step per `delay_ms` of ROS time. On wall time it returns the wait
    (the runner waits); under use_sim_time it waits itself until /clock has moved on, since
    how fast simulated time runs is up to the simulator (`RosClock.wait_until`)."""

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
        clock.wait_until(self._next)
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
            self.transport.log("warn", "use_sim_time: no /clock message yet: the run's time "
                                       "starts at the first one, and stands at 0 until then")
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
        check_transport(self.transport)  # the node hears nothing more: end the run, say why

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
