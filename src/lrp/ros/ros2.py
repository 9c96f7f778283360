"""The ROS 2 transport: one rclpy node, spun on its own thread, for the block API.

Imported only by `lrp run --ros2` and `lrp sim-node --ros2`, so ``import lrp`` never loads
rclpy. Shutdown order matters (seen with the PyPI wheels): shut the context down, then join
the spin thread, then destroy the node; here the executor and the context too, so that the
interpreter's exit has nothing of ROS left to destroy (`lrp.process_exit`). A spin thread that
dies says why on stderr, and the run ends on it (`failure`).
"""

from __future__ import annotations

import sys
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

from .. import process_exit
from ..runtime.backend import BackendError

INSTALL = ("pip install 'ros-jazzy-rclpy[fastrtps]' ros-jazzy-std-msgs ros-jazzy-geometry-msgs "
           "ros-jazzy-sensor-msgs ros-jazzy-nav-msgs (or source a ROS 2 install: "
           "source /opt/ros/jazzy/setup.bash)")
QOS_KEYS = ("depth", "reliability", "durability")
#: How long (s) closing the node waits for its spin thread to end, and how long the whole
#: teardown may take in a process of the command line's before it ends the process.
JOIN_S = 5.0
TEARDOWN_S = 60.0


def import_rclpy() -> Any:
    """rclpy, or BackendError with the command that installs it."""
    try:
        import rclpy
    except ImportError:
        raise BackendError(f"error: ROS 2 (rclpy) is not installed; install it with: {INSTALL}"
                           ) from None
    return rclpy


class Ros2Node:
    """An rclpy node with a spin thread; `Transport` for `lrp.ros.api`."""

    def __init__(self, node_name: str, namespace: str = "", ros_args: tuple[str, ...] = (),
                 use_sim_time: bool = False) -> None:
        self.node_name = node_name
        self.namespace = namespace
        self.ros_args = ros_args
        self.use_sim_time = use_sim_time
        self.node: Any = None
        self._context: Any = None
        self._executor: Any = None
        self._thread: threading.Thread | None = None
        self._failure: str | None = None
        self._clients: dict[tuple[str, type], Any] = {}

    def setup(self) -> None:
        rclpy = import_rclpy()
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        self._context = rclpy.Context()
        args = ["lrp", "--ros-args", *self.ros_args] if self.ros_args else ["lrp"]
        try:
            rclpy.init(args=args, context=self._context)
        except Exception as error:  # bad --ros-args: rcl says what
            raise BackendError(f"error: ROS 2 could not start: {error}") from None
        overrides = [Parameter("use_sim_time", Parameter.Type.BOOL, True)] \
            if self.use_sim_time else []
        try:
            self.node = rclpy.create_node(self.node_name, namespace=self.namespace or None,
                                          context=self._context,
                                          parameter_overrides=overrides,
                                          automatically_declare_parameters_from_overrides=True)
        except Exception as error:  # an invalid node name or namespace
            rclpy.shutdown(context=self._context)
            raise BackendError(f"error: ROS 2 node: {error}") from None
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="lrp-ros2-spin", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy._rclpy_pybind11 import RCLError
        from rclpy.exceptions import InvalidHandle
        from rclpy.executors import ExternalShutdownException

        while True:
            try:
                self._executor.spin()
                return
            except ExternalShutdownException:
                return
            except InvalidHandle:
                # rclpy's executor met an entity the interpreter's thread destroyed while it
                # waited (a live edit closed a handle); it does not catch this everywhere.
                # Seen: the spin thread died and the node stopped hearing anything.
                continue
            except RCLError as error:
                # The same for an action client destroyed while the executor put its
                # waitables in a wait set (seen under load): "Failed to add
                # 'rcl_action_client_t' to wait set: action client pointer is invalid". The
                # next wait no longer has it. Any other rcl error ends the thread.
                if "pointer is invalid" in str(error):
                    continue
                self._died(error)
                return
            except Exception as error:  # noqa: BLE001 - reported, and the run ends on it
                self._died(error)
                return

    def _died(self, error: BaseException) -> None:
        """The spin thread ends on `error`: nothing reaches the node any more (messages,
        /clock, service answers). Unless the node is shutting down anyway, say so on stderr
        with the traceback; `failure()` tells the run, which ends on it."""
        if self._context is None or not self._context.ok():
            return
        self._failure = (f"error: ROS 2: the node's spin thread stopped on "
                         f"{type(error).__name__}: {error}; the node hears nothing more "
                         "(topics, /clock, services), so the run ends")
        sys.stderr.write(f"{self._failure}\n")
        traceback.print_exception(error, file=sys.stderr)
        sys.stderr.flush()

    def failure(self) -> str | None:
        """Why the node no longer hears anything (its spin thread died), or None."""
        return self._failure

    def wait_for_clock(self, timeout: float = 20.0) -> bool:
        """Under use_sim_time: wait until a /clock message has set the time."""
        deadline = time.monotonic() + timeout
        while self.node.get_clock().now().nanoseconds == 0:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def close(self) -> None:
        """Shut the node down completely, in the order that works (see above): the context,
        the spin thread, the executor, the node, and last the context's own resources (the
        DDS participant), so that nothing of ROS is left for the interpreter's exit to
        destroy (a hang seen at exit, under load, was there: `lrp.process_exit`)."""
        if self._context is None:
            return
        import rclpy

        context, self._context = self._context, None
        process_exit.watch_teardown(TEARDOWN_S)
        try:
            self._teardown(rclpy, context)
        finally:
            process_exit.teardown_done()
        process_exit.exit_directly()

    def _teardown(self, rclpy: Any, context: Any) -> None:
        if context.ok():
            rclpy.shutdown(context=context)
        if self._thread is not None:
            self._thread.join(timeout=JOIN_S)
            if self._thread.is_alive():
                # Destroying the node under a live spin thread aborts the process (seen:
                # "terminate called without an active exception"): leave it to the exit.
                sys.stderr.write(f"warning: ROS 2: the spin thread did not end within "
                                 f"{JOIN_S:g} s of the shutdown; the node is left to the "
                                 "process's exit\n")
                return
        if self._executor is not None:  # none if the node could not be made
            self._executor.shutdown(timeout_sec=JOIN_S)
        if self.node is not None:
            self.node.destroy_node()
        context.destroy()

    # -- the Transport of lrp.ros.api -----------------------------------------------------

    def _qos(self, qos: dict[str, Any]) -> Any:
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        unknown = sorted(set(qos) - set(QOS_KEYS))
        if unknown:
            raise TypeError(f"unknown QoS setting {unknown[0]!r} (ROS 2 takes: "
                            f"{', '.join(QOS_KEYS)})")
        profile = QoSProfile(depth=int(qos.get("depth", 10)))
        if "reliability" in qos:
            profile.reliability = _policy(ReliabilityPolicy, qos["reliability"], "reliability")
        if "durability" in qos:
            profile.durability = _policy(DurabilityPolicy, qos["durability"], "durability")
        return profile

    def create_publisher(self, topic: str, cls: type, qos: dict[str, Any]) -> Any:
        return self.node.create_publisher(cls, topic, self._qos(qos))

    def publish(self, raw: Any, message: Any) -> None:
        raw.publish(message)

    def destroy_publisher(self, raw: Any) -> None:
        self.node.destroy_publisher(raw)

    def create_subscription(self, topic: str, cls: type, qos: dict[str, Any],
                            callback: Callable[[Any], None]) -> Any:
        return self.node.create_subscription(cls, topic, callback, self._qos(qos))

    def destroy_subscription(self, raw: Any) -> None:
        self.node.destroy_subscription(raw)

    def call(self, service: str, cls: type, request: Any, timeout: float) -> Any:
        key = (service, cls)
        client = self._clients.get(key)
        if client is None:
            client = self._clients[key] = self.node.create_client(cls, service)
        started = time.monotonic()
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {service} is not available (waited {timeout:g} s)")
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        if not done.wait(max(0.0, timeout - (time.monotonic() - started))):
            future.cancel()
            raise TimeoutError(f"service {service} did not answer within {timeout:g} s")
        return future.result()

    def action_client(self, name: str, cls: type) -> Any:
        return _ActionClient(self.node, name, cls)

    def param(self, name: str, default: Any) -> Any:
        if not self.node.has_parameter(name):
            return default
        value = self.node.get_parameter(name).value
        return default if value is None else value

    def now_seconds(self) -> float:
        return float(self.node.get_clock().now().nanoseconds) / 1e9

    def log(self, level: str, text: str) -> None:
        logger = self.node.get_logger()
        getattr(logger, "warning" if level == "warn" else level)(text)

    def graph_name(self, topic: str) -> str:
        return str(self.node.resolve_topic_name(topic))


def _policy(enum: Any, value: object, what: str) -> Any:
    names = [m.name.lower() for m in enum if m.name not in ("SYSTEM_DEFAULT", "UNKNOWN")]
    if isinstance(value, str) and value.lower() in names:
        return enum[value.upper()]
    raise ValueError(f"QoS {what} must be one of {', '.join(names)}, got {value!r}")


_STATUS = {4: "succeeded", 5: "canceled", 6: "aborted"}


class _ActionClient:
    """rclpy's ActionClient behind the small interface `lrp.ros.actions.Action` uses."""

    def __init__(self, node: Any, name: str, cls: type) -> None:
        from rclpy.action import ActionClient

        self._node = node
        self.name = name
        self._client = ActionClient(node, cls, name)

    def send(self, goal: Any, report: Callable[..., None], timeout: float) -> Any:
        if not self._client.wait_for_server(timeout_sec=timeout):
            raise TimeoutError(f"no server for action {self.name} (waited {timeout:g} s)")
        holder: dict[str, Any] = {}

        def accepted(future: Any) -> None:
            handle = future.result()
            if not handle.accepted:
                report(status="rejected")
                return
            holder["handle"] = handle
            report(status="accepted")
            handle.get_result_async().add_done_callback(finished)

        def finished(future: Any) -> None:
            response = future.result()
            report(status=_STATUS.get(response.status, f"status {response.status}"),
                   result=response.result)

        sent = self._client.send_goal_async(
            goal, feedback_callback=lambda message: report(feedback=message.feedback))
        sent.add_done_callback(accepted)
        return holder

    def cancel(self, token: Any) -> None:
        handle = token.get("handle")
        if handle is not None:
            handle.cancel_goal_async()

    def destroy(self) -> None:
        self._client.destroy()
