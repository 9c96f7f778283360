"""The ROS 1 transport: rospy (from Debian's packages), one node per process.

Imported only by `lrp run --ros1` and `lrp sim-node --ros1`. rospy does not register again
with a master that was restarted, so a watchdog thread asks the master for its pid twice a
second and, when a new master answers, tells it about every topic and service of this
process's node (publishers, subscriptions, action clients' topics), as rospy does once at
start. Connections to peers that stayed up are kept.
"""

from __future__ import annotations

import os
import threading
import time
import xmlrpc.client
from collections.abc import Callable
from typing import Any

from ..runtime.backend import BackendError

INSTALL = ("apt-get install -y --no-install-recommends python3-rospy python3-rosmaster "
           "python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs "
           "python3-std-srvs (then put /usr/lib/python3/dist-packages on the path with a .pth "
           "file, see docs/ros.md)")
QOS_KEYS = ("queue_size", "latch")


def import_rospy() -> Any:
    try:
        import rospy
    except ImportError:
        raise BackendError(f"error: ROS 1 (rospy) is not installed; install it with: {INSTALL}"
                           ) from None
    return rospy


def master_uri() -> str:
    return os.environ.get("ROS_MASTER_URI", "http://localhost:11311")


def master_pid(uri: str, timeout: float = 0.5) -> int | None:
    """The pid of the master at `uri`, or None if none answers."""
    import socket

    previous = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        with xmlrpc.client.ServerProxy(uri) as master:
            answer: Any = master.getPid("/lrp_probe")
        code, _, pid = answer
        return int(pid) if code == 1 else None
    except (OSError, xmlrpc.client.Error):
        return None
    finally:
        socket.setdefaulttimeout(previous)


class _Registration:
    """A publisher or subscription of lrp's, unregistered when closed."""

    def __init__(self, raw: Any) -> None:
        self.raw = raw
        self.closed = False


class Ros1Node:
    """The rospy node of this process; `Transport` for `lrp.ros.api`."""

    def __init__(self, node_name: str, namespace: str = "", remaps: tuple[str, ...] = (),
                 use_sim_time: bool = False) -> None:
        self.node_name = node_name
        self.namespace = namespace
        self.remaps = remaps
        self.use_sim_time = use_sim_time
        self._registrations: list[_Registration] = []
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._watchdog: threading.Thread | None = None
        self.reconnects = 0
        self._started = False

    def setup(self) -> None:
        if self.namespace:  # rospy reads it once, when it is first imported
            os.environ["ROS_NAMESPACE"] = self.namespace
        rospy = import_rospy()
        wanted = "/" + self.namespace.strip("/")
        if self.namespace and rospy.names.get_namespace().rstrip("/") != wanted.rstrip("/"):
            raise BackendError(f"error: --namespace {self.namespace}: rospy was imported "
                               "before; set ROS_NAMESPACE instead")
        uri = master_uri()
        pid = master_pid(uri, 2.0)
        if pid is None:
            raise BackendError(f"error: no ROS master at {uri}: start one (rosmaster --core) "
                               "or set ROS_MASTER_URI")
        if self.use_sim_time:
            with xmlrpc.client.ServerProxy(uri) as master:
                master.setParam("/lrp", "/use_sim_time", True)
        argv = ["lrp", *self.remaps]
        try:
            rospy.init_node(self.node_name, argv=argv, disable_signals=True,
                            disable_rosout=False)
        except rospy.exceptions.ROSException as error:
            raise BackendError(f"error: ROS 1 node: {error}") from None
        self._started = True
        self._pid = pid
        self._watchdog = threading.Thread(target=self._watch, name="lrp-ros1-master",
                                          daemon=True)
        self._watchdog.start()

    def wait_for_clock(self, timeout: float = 20.0) -> bool:
        """Under use_sim_time: wait until a /clock message has set the time."""
        import rospy

        deadline = time.monotonic() + timeout
        while rospy.get_rostime().is_zero():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
        return True

    def _watch(self) -> None:
        uri = master_uri()
        while not self._stop.wait(0.5):
            pid = master_pid(uri)
            if pid is None or pid == self._pid:
                continue
            try:  # a new master: it knows nothing of us
                self._register_again(uri)
            except (OSError, xmlrpc.client.Error):
                continue  # gone again before we were done: try again on the next poll
            self._pid = pid
            self.reconnects += 1

    def _register_again(self, uri: str) -> None:
        """What rospy's RegManager does once at start, again: register every publication,
        subscription and service of the node, and connect the subscriptions to the
        publishers the master knows."""
        import rospy
        from rospy.impl import registration

        topics = registration.get_topic_manager()
        services = registration.get_service_manager()
        managers = [listener for listener in registration.get_registration_listeners().listeners
                    if isinstance(listener, registration.RegManager)]
        caller, node = rospy.get_caller_id(), rospy.core.get_node_uri()
        with topics.lock, services.lock, xmlrpc.client.ServerProxy(uri) as master:
            for name, type_ in topics.get_publications():
                master.registerPublisher(caller, name, type_, node)
            for name, type_ in topics.get_subscriptions():
                answer: Any = master.registerSubscriber(caller, name, type_, node)
                code, _, publishers = answer
                if code == 1:
                    for manager in managers:
                        manager.publisher_update(name, publishers)
            for name, service in services.get_services():
                master.registerService(caller, name, service, node)

    def close(self) -> None:
        self._stop.set()
        if self._watchdog is not None:
            self._watchdog.join(timeout=2.0)
        if self._started:
            import rospy

            with self._lock:
                for registration in self._registrations:
                    if not registration.closed:
                        registration.raw.unregister()
                        registration.closed = True
            rospy.signal_shutdown("lrp run ended")
            self._started = False

    # -- the Transport of lrp.ros.api -----------------------------------------------------

    def _options(self, qos: dict[str, Any]) -> dict[str, Any]:
        unknown = sorted(set(qos) - set(QOS_KEYS))
        if unknown:
            raise TypeError(f"unknown option {unknown[0]!r} (ROS 1 takes: "
                            f"{', '.join(QOS_KEYS)})")
        return {"queue_size": int(qos.get("queue_size", 10))}

    def _register(self, make: Callable[[], Any]) -> _Registration:
        registration = _Registration(make())
        with self._lock:
            self._registrations.append(registration)
        return registration

    def create_publisher(self, topic: str, cls: type, qos: dict[str, Any]) -> Any:
        import rospy

        options = self._options(qos)
        latch = bool(qos.get("latch", False))
        return self._register(lambda: rospy.Publisher(topic, cls, latch=latch, **options))

    def publish(self, raw: Any, message: Any) -> None:
        raw.raw.publish(message)

    def _unregister(self, raw: Any) -> None:
        with self._lock:
            if not raw.closed:
                raw.closed = True
                raw.raw.unregister()
                self._registrations.remove(raw)

    destroy_publisher = _unregister
    destroy_subscription = _unregister

    def create_subscription(self, topic: str, cls: type, qos: dict[str, Any],
                            callback: Callable[[Any], None]) -> Any:
        import rospy

        options = self._options(qos)
        return self._register(lambda: rospy.Subscriber(topic, cls, callback, **options))

    def call(self, service: str, cls: type, request: Any, timeout: float) -> Any:
        import rospy

        try:
            rospy.wait_for_service(service, timeout=timeout)
        except rospy.exceptions.ROSException:
            raise TimeoutError(f"service {service} is not available (waited {timeout:g} s)"
                               ) from None
        answer: dict[str, Any] = {}

        def ask() -> None:
            proxy = rospy.ServiceProxy(service, cls)
            try:
                answer["response"] = proxy(request)
            except Exception as error:  # rospy.ServiceException and transport errors
                answer["error"] = error
            finally:
                proxy.close()

        worker = threading.Thread(target=ask, daemon=True)
        started = time.monotonic()
        worker.start()
        worker.join(max(0.0, timeout - (time.monotonic() - started)) + 0.05)
        if worker.is_alive():
            raise TimeoutError(f"service {service} did not answer within {timeout:g} s")
        if "error" in answer:
            raise RuntimeError(f"service {service} failed: {answer['error']}")
        return answer["response"]

    def action_client(self, name: str, cls: type) -> Any:
        from .ros1_actions import ActionlibClient

        return ActionlibClient(name, cls)

    def param(self, name: str, default: Any) -> Any:
        import rospy

        return rospy.get_param(name, default)

    def now_seconds(self) -> float:
        import rospy

        return float(rospy.get_rostime().to_sec())

    def log(self, level: str, text: str) -> None:
        import rospy

        {"debug": rospy.logdebug, "info": rospy.loginfo, "warn": rospy.logwarn,
         "error": rospy.logerr}[level](text)

    def graph_name(self, topic: str) -> str:
        import rospy

        return str(rospy.resolve_name(topic))
