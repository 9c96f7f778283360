"""The simulated robot's host bindings: the device objects of `lrp.runtime.devices`.

They moved to the runtime layer (standard library only) so that other robot bridges offer
the same names without loading the simulator; this module keeps the old import path.
"""

from ..runtime.devices import (
    Bumper,
    LightSensor,
    Motor,
    RangeSensor,
    RobotPort,
    RobotProbe,
    make_bindings,
)

__all__ = [
    "Bumper", "LightSensor", "Motor", "RangeSensor", "RobotPort", "RobotProbe", "make_bindings",
]
