"""``lrp sim-node --lockstep`` without ROS: the world waits for a robot's controller instead
of running ahead of it (a loaded machine then changes how long a run takes, not what the
robot does). A fake transport stands in for the ROS node."""

from __future__ import annotations

import math
import threading
import time
from types import SimpleNamespace
from typing import Any

import pytest

from lrp.cli import simulated
from lrp.ros import messages, simnode

WAIT_S = 60.0  # a deadline on conditions only; they normally hold within milliseconds


class FakeTransport:
    """Publishers are names; the one subscription (cmd_vel) is kept to call."""

    def __init__(self) -> None:
        self.command: Any = None

    def create_publisher(self, topic: str, cls: type, qos: dict[str, Any]) -> str:
        return topic

    def create_subscription(self, topic: str, cls: type, qos: dict[str, Any],
                            callback: Any) -> str:
        self.command = callback
        return topic

    def publish(self, publisher: str, message: Any) -> None:
        pass


class CountingEvent(threading.Event):
    """An Event that counts the waits on it: how the test sees the world waiting."""

    def __init__(self) -> None:
        super().__init__()
        self.waits = 0

    def wait(self, timeout: float | None = None) -> bool:
        self.waits += 1
        return super().wait(timeout)


def until(condition: Any, what: str) -> None:
    deadline = time.monotonic() + WAIT_S
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.001)


@pytest.fixture
def node(monkeypatch):
    monkeypatch.setattr(messages, "resolve", lambda name, kind="msg": object)
    monkeypatch.setattr(simnode, "build", lambda cls, fields: fields)
    monkeypatch.setattr(simnode, "LOCKSTEP_WAIT_S", WAIT_S)  # here it waits for a command
    fleet = simulated.make_fleet(simulated.choose_world("line", None), 1)
    made = simnode.SimNode(FakeTransport(), fleet, 2, speed=math.inf, lockstep=True)
    made._arrived = made.robots[0].arrived = CountingEvent()
    stop = threading.Event()
    runner = threading.Thread(target=made.run, kwargs={"stop": stop}, daemon=True)
    runner.start()
    yield made
    stop.set()
    runner.join(WAIT_S)
    assert not runner.is_alive()


def drive(node: simnode.SimNode) -> float:
    """Send a forward command, as a controller's cmd_vel; the simulated time it came at."""
    node.transport.command(SimpleNamespace(linear=SimpleNamespace(x=0.1),
                                           angular=SimpleNamespace(z=0.0)))
    return node.robots[0].command[2]


def test_without_a_command_the_world_runs_freely(node):
    until(lambda: node.fleet.time_ms > 2 * simnode.COMMAND_TIMEOUT_MS, "simulated time")


def test_the_world_waits_for_a_controller_that_fell_behind(node):
    until(lambda: node.fleet.time_ms > 100, "the world running")
    sent = drive(node)
    until(lambda: node._arrived.waits > 0, "the world waiting for the next command")
    held = node.fleet.time_ms
    assert sent + simnode.LOCKSTEP_LEAD_MS <= held <= sent + simnode.LOCKSTEP_LEAD_MS + 10
    waits = node._arrived.waits
    until(lambda: node._arrived.waits > waits + 2, "more waits")
    assert node.fleet.time_ms == held  # no step while the controller is silent
    drive(node)
    until(lambda: node.fleet.time_ms >= held + simnode.LOCKSTEP_LEAD_MS, "steps after it")


def test_a_silent_controller_holds_each_step_back_only_until_its_robot_stops(node,
                                                                             monkeypatch):
    monkeypatch.setattr(simnode, "LOCKSTEP_WAIT_S", 0.001)
    sent = drive(node)
    stopped = sent + simnode.COMMAND_TIMEOUT_MS + 10  # the robot has stopped: no more waits
    until(lambda: node.fleet.time_ms > stopped, "the world going on, a step a wait")
    waits = node._arrived.waits
    until(lambda: node.fleet.time_ms > stopped + 1000, "the world running freely")
    assert node._arrived.waits == waits
