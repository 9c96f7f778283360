"""The simulated robot's host bindings: the device objects of `lrp.runtime.devices`.

They moved to the runtime layer (standard library only) so that other robot bridges offer
the same names without loading the simulator; this module keeps the old import path. A
simulation's own motors are `SimMotor`s (`sim_bindings`): the same devices, with a command
queued in one Python call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from ..runtime.devices import (
    Bumper,
    LightSensor,
    Motor,
    RangeSensor,
    RobotPort,
    RobotProbe,
    Wheel,
    make_bindings,
)

__all__ = [
    "Bumper", "LightSensor", "Motor", "RangeSensor", "RobotPort", "RobotProbe", "SimMotor",
    "make_bindings", "sim_bindings",
]


class CommandPort(RobotPort, Protocol):
    """A port whose motors' commands are its own (`Drive.commands`)."""

    def motor_commands(self, wheels: tuple[Wheel, ...], name: str) -> tuple[
            Callable[[float], None], Callable[[float], None]]:
        """The ``forward`` and ``backward`` of a motor for `wheels` named `name`."""


class SimMotor(Motor):
    """A `Motor` whose ``forward`` and ``backward`` are the port's own (`motor_commands`):
    the same checks, errors and queued travel, without the method's call in between (a
    program drives a motor every step)."""

    __slots__ = ("forward", "backward")  # (instance values that shadow the methods)

    def __init__(self, port: CommandPort, wheels: tuple[Wheel, ...], name: str) -> None:
        super().__init__(port, wheels, name)
        self.forward, self.backward = port.motor_commands(  # type: ignore[method-assign, assignment]
            wheels, name)


def sim_bindings(port: CommandPort) -> dict[str, Any]:
    """`make_bindings` for a simulation: the same names and devices, in the same order, its
    motors `SimMotor`s (made as such, not made as `Motor`s and replaced)."""
    return make_bindings(port, SimMotor)
