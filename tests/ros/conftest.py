"""Real ROS for the tests: one version per invocation (``LRP_ROS_TESTS=2`` or ``1``).

ROS 2 runs only inside a private network namespace (the Makefile's ``unshare --net``) with
discovery limited to localhost. ROS 1 gets a rosmaster on a free port for the session,
stopped with SIGTERM. The test process holds one lrp ROS node for the session (rospy allows
one per process); every other node is a subprocess.
"""

from __future__ import annotations

import json
import math
import os
import queue
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

VERSION = int(os.environ.get("LRP_ROS_TESTS", "0") or 0)
HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
TIMEOUT = 120.0  # generous: a ROS process can take tens of seconds to start under load


def pytest_configure(config: pytest.Config) -> None:
    # Warnings from inside ROS itself (seen): not ours to fix, and they are not errors here.
    for warning in ("module 'sre_(parse|constants|compile)' is deprecated",
                    "notifyAll\\(\\) is deprecated",
                    "setDaemon\\(\\) is deprecated", "isAlive\\(\\) is deprecated"):
        config.addinivalue_line("filterwarnings", f"ignore:{warning}:DeprecationWarning")
    if VERSION == 1:  # rospy's own XML-RPC and TCPROS sockets, left for the collector
        config.addinivalue_line("filterwarnings", "ignore:unclosed <socket:ResourceWarning")
        config.addinivalue_line("filterwarnings",
                                "ignore::pytest.PytestUnraisableExceptionWarning")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    mine, other = (f"ros{VERSION}", "ros1" if VERSION == 2 else "ros2")
    skip = pytest.mark.skip(reason=f"this invocation runs ROS {VERSION} only")
    for item in items:
        if other in item.keywords and mine not in item.keywords:
            item.add_marker(skip)


def wait_until(predicate: Callable[[], Any], timeout: float = TIMEOUT, what: str = "") -> Any:
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.02)


class Process:
    """A subprocess whose stdout lines and stderr are collected on threads."""

    def __init__(self, args: list[str], env: dict[str, str]) -> None:
        self.args = args
        self.popen = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      stdin=subprocess.DEVNULL, text=True, env=env)
        self.lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        self.stderr = ""
        self._errors: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self._error_reader = threading.Thread(target=self._read_errors, daemon=True)
        self._error_reader.start()

    def _read(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            self.lines.put(line.rstrip("\n"))

    def _read_errors(self) -> None:
        assert self.popen.stderr is not None
        for line in self.popen.stderr:
            self._errors.append(line)

    def stderr_so_far(self) -> str:
        return "".join(self._errors)

    def next_line(self, timeout: float = TIMEOUT) -> str:
        try:
            line = self.lines.get(timeout=timeout)
        except queue.Empty:
            raise AssertionError(f"no output from {self.args[:5]} in {timeout:g} s; stderr "
                                 f"(its threads' stacks, then SIGTERM): "
                                 f"{self.finish(dump=True)}") from None
        self.seen.append(line)
        return line

    def json_line(self, timeout: float = TIMEOUT) -> Any:
        return json.loads(self.next_line(timeout))

    def finish(self, timeout: float = TIMEOUT, *, dump: bool = False) -> str:
        """Stop it with SIGTERM (if still running); its stderr. With `dump`, a process
        started through launch.py first writes every thread's stack to it (SIGUSR1)."""
        if self.popen.poll() is None:
            if dump and str(HERE / "launch.py") in self.args:
                self.popen.send_signal(signal.SIGUSR1)
                try:  # a failure's diagnosis: let the stacks be written before SIGTERM
                    wait_until(lambda: "most recent call first" in self.stderr_so_far()
                               or self.popen.poll() is not None, 30.0, "the stacks")
                except AssertionError:
                    pass
            self.popen.terminate()
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
        self._error_reader.join(timeout)
        self._reader.join(timeout)
        for pipe in (self.popen.stdout, self.popen.stderr):
            if pipe is not None and not self._reader.is_alive():
                pipe.close()
        self.stderr = self.stderr_so_far()
        return self.stderr

    def wait(self, timeout: float = TIMEOUT) -> int:
        try:
            self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            stderr = self.finish(dump=True)
            raise AssertionError(f"{self.args[:6]} did not end in {timeout:g} s; its stderr "
                                 f"(its threads' stacks, then SIGTERM): {stderr}") from None
        self.finish()
        return self.popen.returncode


@pytest.fixture(scope="session")
def ros_env() -> Iterator[dict[str, str]]:
    """The environment every ROS process of the session gets."""
    env = dict(os.environ, PYTHONUNBUFFERED="1", CI="true")
    if VERSION == 2:
        if os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") != "LOCALHOST":
            pytest.exit("the ROS 2 tests run inside a network namespace with "
                        "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: use make test-ros2", 2)
        yield env
        return
    if not os.path.exists("/usr/bin/rosmaster"):
        pytest.exit("ROS 1 is not installed: use make test-ros1", 2)
    home = tempfile.mkdtemp(prefix="lrp-roshome-")
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}", ROS_IP="127.0.0.1",
               ROS_HOME=home)
    env.pop("ROS_HOSTNAME", None)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    master = RosMaster(env)
    master.start()
    env["LRP_TEST_MASTER"] = "1"
    yield env
    master.stop()
    shutil.rmtree(home, ignore_errors=True)


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class RosMaster:
    """``rosmaster --core`` on the port of ROS_MASTER_URI."""

    current: RosMaster | None = None

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self.uri = env["ROS_MASTER_URI"]
        self.proc: subprocess.Popen[bytes] | None = None
        RosMaster.current = self

    def start(self) -> None:
        port = self.uri.rsplit(":", 1)[1]
        self.proc = subprocess.Popen(["/usr/bin/rosmaster", "--core", "-p", port], env=self.env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        wait_until(self.online, what="rosmaster")

    def online(self) -> bool:
        try:
            with xmlrpc.client.ServerProxy(self.uri) as master:
                master.getPid("/pytest")
            return True
        except OSError:
            assert self.proc is not None and self.proc.poll() is None, "rosmaster died"
            return False

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.terminate()  # SIGTERM: SIGINT is ignored in non-interactive shells
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.proc = None

    def system_state(self) -> Any:
        with xmlrpc.client.ServerProxy(self.uri) as master:
            code, _, state = master.getSystemState("/pytest")
        assert code == 1
        return state


@pytest.fixture(scope="session")
def backend(ros_env: dict[str, str]) -> Iterator[Any]:
    """The test process's own lrp ROS node (an `lrp.ros.backend.RosBackend`, set up)."""
    from lrp.ros.backend import RosBackend

    node = RosBackend(VERSION, node_name="lrp_test")
    node.setup()
    yield node
    node.close()


@pytest.fixture
def ros(backend: Any) -> Iterator[Any]:
    """The ``ros`` object of blocks; whatever a test leaves open is closed after it."""
    yield backend.ros
    backend.ros.close_all()


@pytest.fixture
def spawn(ros_env: dict[str, str]) -> Iterator[Callable[..., Process]]:
    """Start subprocesses (peers, lrp itself); all are stopped after the test."""
    started: list[Process] = []

    def start(*args: str, python: bool = True) -> Process:
        command = [sys.executable, str(HERE / "launch.py"), *args] if python else list(args)
        process = Process(command, ros_env)
        started.append(process)
        return process

    yield start
    for process in started:
        process.finish()


@pytest.fixture
def peer(spawn: Callable[..., Process]) -> Callable[..., Process]:
    """``peer(role, *args)``: a plain rclpy/rospy process (tests/ros/peer.py), ready."""

    def start(role: str, *args: str) -> Process:
        process = spawn(str(HERE / "peer.py"), str(VERSION), role, *args)
        assert process.next_line() == '"ready"'
        return process

    return start


@pytest.fixture
def interpreter(backend: Any, ros: Any) -> Callable[[str], Any]:
    """``interpreter(program)``: an Interpreter in this process on the session node.

    It has no slow-block budget: a block calling ROS takes wall time (discovery, a first
    import, a loaded machine), and a slow-block warning beside the notifications a test
    expects would make the test depend on how busy the machine is."""
    import lrp

    def make(program: str) -> Any:
        made = lrp.Interpreter(program, backend.bindings(), backend.clock, filename="t.lrp",
                               slow_block_ms=math.inf)
        backend.attach(made)
        return made

    return make


def step_until(interpreter: Any, predicate: Callable[[], Any], what: str) -> Any:
    """Step `interpreter` every 10 ms until `predicate` holds."""

    def stepped() -> Any:
        interpreter.step()
        return predicate()

    return wait_until(stepped, what=what)


def lrp_args(*args: str) -> list[str]:
    """``python -m lrp ARGS``; `lrp run` without its block timeout (``--block-timeout 0``):
    creating a ROS entity in a block takes wall time (seconds on a loaded machine), and the
    default 2 s watchdog then interrupted an initialiser, leaving the program without it."""
    if args and args[0] == "run":
        args = ("run", "--block-timeout", "0", *args[1:])
    return ["-m", "lrp", *args]


def ros_flag() -> str:
    return f"--ros{VERSION}"


def publisher_count(backend: Any, topic: str) -> int:
    """How many publishers the graph has on `topic` (all processes)."""
    if VERSION == 2:
        return int(backend.transport.node.count_publishers(topic))
    return _master_count(topic, 0)


def subscriber_count(backend: Any, topic: str) -> int:
    if VERSION == 2:
        return int(backend.transport.node.count_subscribers(topic))
    return _master_count(topic, 1)


def _master_count(topic: str, column: int) -> int:
    assert RosMaster.current is not None
    for name, nodes in RosMaster.current.system_state()[column]:
        if name == topic:
            return len(nodes)
    return 0


@pytest.fixture
def write(tmp_path: Path) -> Callable[[str], str]:
    """Write a program to a file; its path."""
    count = 0

    def make(text: str) -> str:
        nonlocal count
        count += 1
        path = tmp_path / f"program{count}.lrp"
        path.write_text(text, encoding="utf-8")
        return str(path)

    return make
