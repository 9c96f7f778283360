"""Shared fixtures: a ManualClock, and a scripted fake robot (light sensor, bumper, motors).

No test sleeps: time is a `ManualClock` the test advances, and sensors return what the test
scripted. Motors record every command so tests can assert what a block did.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from typing import Any

import pytest

import lrp

# The ROS suites (tests/ros) run in their own venvs and invocations (make test-ros2 /
# test-ros1, which set LRP_ROS_TESTS): the main suite never imports ROS.
collect_ignore_glob = [] if os.environ.get("LRP_ROS_TESTS") else ["ros/*"]

# Tests start `python -m lrp` in other working folders (a temporary copy of a program, say):
# a relative PYTHONPATH (`PYTHONPATH=src pytest` in a second checkout) would then name nothing
# there, and those processes would quietly import the package the venv was installed from.
if os.environ.get("PYTHONPATH"):
    os.environ["PYTHONPATH"] = os.pathsep.join(
        os.path.abspath(entry) for entry in os.environ["PYTHONPATH"].split(os.pathsep) if entry)


class ScriptedLight:
    """A light sensor: `read()` returns `value`, or the next reading of a script if one is
    queued (the last reading repeats once the script runs out)."""

    ON_LINE = 40  # below lightthresh - 10 with the paper's threshold of 128
    OFF_LINE = 200  # above lightthresh + 10

    def __init__(self, value: int = ON_LINE) -> None:
        self.value = value
        self.script: list[int] = []
        self.reads = 0

    def play(self, readings: Iterable[int]) -> None:
        self.script.extend(readings)

    def read(self) -> int:
        self.reads += 1
        if self.script:
            self.value = self.script.pop(0)
        return self.value


class Bumper:
    def __init__(self) -> None:
        self.pressed = False

    def is_pressed(self) -> bool:
        return self.pressed


class Motor:
    """Records commands as ``(name, "forward" | "backward", distance)``."""

    def __init__(self, name: str, log: list[tuple[str, str, Any]]) -> None:
        self.name = name
        self.log = log

    def forward(self, distance: Any) -> None:
        self.log.append((self.name, "forward", distance))

    def backward(self, distance: Any) -> None:
        self.log.append((self.name, "backward", distance))


class Robot:
    """The bindings the paper's line follower uses, all scripted."""

    def __init__(self) -> None:
        self.commands: list[tuple[str, str, Any]] = []
        self.light = ScriptedLight()
        self.bumper = Bumper()
        self.motors = Motor("motors", self.commands)
        self.leftmotor = Motor("leftmotor", self.commands)
        self.rightmotor = Motor("rightmotor", self.commands)

    def bindings(self) -> dict[str, Any]:
        return {
            "light": self.light, "bumper": self.bumper, "motors": self.motors,
            "leftmotor": self.leftmotor, "rightmotor": self.rightmotor,
        }

    def take_commands(self) -> list[tuple[str, str, Any]]:
        """The commands since the last call."""
        taken = list(self.commands)
        self.commands.clear()
        return taken


@pytest.fixture
def clock() -> lrp.ManualClock:
    return lrp.ManualClock()


@pytest.fixture
def robot() -> Robot:
    return Robot()


Make = Callable[..., lrp.Interpreter]


@pytest.fixture
def make(clock: lrp.ManualClock) -> Make:
    """``make(source, **bindings)``: an interpreter on the test's ManualClock.

    The keywords `slow_block_ms`, `timer`, `filename` and `update_policy` go to the
    interpreter; every other keyword is a host binding.
    """

    def build(source: str, **bindings: Any) -> lrp.Interpreter:
        options: dict[str, Any] = {}
        for option in ("slow_block_ms", "timer", "filename", "update_policy"):
            if option in bindings:
                options[option] = bindings.pop(option)
        return lrp.Interpreter(source, bindings=bindings, clock=clock, **options)

    return build

