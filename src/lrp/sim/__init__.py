"""The built-in 2D simulator: a small differential-drive robot on a floor with a line and obstacles.

`Simulation` runs one robot in one `World` (loaded from TOML with `load_world`); its `clock`
drives simulated time and `bindings()` gives LRP blocks the robot's devices. Plotting lives in
`lrp.sim.plot` and is imported only on demand.
"""

from .robot import Wheel
from .simulation import Observation, SensorNoise, SimClock, Simulation
from .trajectory import Sample
from .world import Box, FloorLine, Pose, RobotSpec, Wall, World
from .worldfile import WorldError, builtin_worlds, load_world, parse_world

__all__ = [
    "Box", "FloorLine", "Observation", "Pose", "RobotSpec", "Sample", "SensorNoise", "SimClock",
    "Simulation", "Wall", "Wheel", "World", "WorldError", "builtin_worlds", "load_world",
    "parse_world",
]
