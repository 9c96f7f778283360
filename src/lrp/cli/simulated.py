"""The simulator as a robot backend (``lrp run --sim line``), through `lrp.sim`'s public API.

Imported only when a simulated run is asked for, so the rest of the command line does not
load numpy, shapely or matplotlib. Each interpretation step is `STEP_MS` of simulated time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..language.check import did_you_mean
from ..runtime import Clock, Record, UpdateResult
from ..runtime.backend import BackendError, RunEvent
from ..runtime.notices import wants
from .guard import describe_os_error
from .outfile import replace_atomically
from .source import InputError, read_text

if TYPE_CHECKING:
    from ..sim import Simulation, World

#: Simulated time per interpretation step, ms (fixed, whatever the pacing).
STEP_MS = 10.0


def plot_formats() -> list[str]:
    """The file extensions ``--plot`` can write: matplotlib's formats (``png``, ``svg``...)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return sorted(FigureCanvasAgg.get_supported_filetypes())


def choose_world(sim_world: str | None, world_file: str | None) -> World:
    """The world to simulate: a built-in by name, or a TOML file read like every input."""
    from ..sim import WorldError, builtin_worlds, load_world, parse_world

    try:
        if world_file is not None:
            text = read_text(world_file)
            return parse_world(text, world_file, default_name=Path(world_file).stem)
        name = sim_world or ""
        names = builtin_worlds()
        if name not in names:
            raise BackendError(
                f"error: no built-in world '{name}'{did_you_mean(name, names)} (built-in: "
                f"{', '.join(names) or 'none'}); use --world PATH.toml for a file"
            )
        return load_world(name)
    except InputError as error:
        raise BackendError(str(error)) from None
    except WorldError as error:
        raise BackendError(f"error: {error}") from None


@wants()
def _unheard(record: RunEvent) -> None:
    """The records of a run whose trajectory is not labelled: none is wanted."""


def make_fleet(world: World, robots: int) -> Any:
    """`robots` robots in `world` (an `lrp.sim.fleet.Fleet`), for ``lrp sim-node``."""
    from ..sim.fleet import Fleet

    try:
        return Fleet(world, robots, dt_ms=STEP_MS)
    except ValueError as error:
        raise BackendError(f"error: --robots {robots}: {error}") from None


class SimBackend:
    """One `lrp.sim.Simulation`: its devices as bindings, its clock as interpreter time.

    After every step the world advances by the step's dt; its trajectory samples are
    labelled with the active states of the root instances (unless `labels` is false: a run
    whose trajectory nobody draws, `lrp run` without ``--plot``, hears no record at all);
    `close()` writes the ``--plot`` PNG. The trajectory is bounded (see
    `lrp.sim.trajectory`) unless `whole_trajectory` (a bounded run that is plotted keeps
    every sample).
    """

    def __init__(
        self,
        world: World | str | Path,
        *,
        seed: int = 0,
        noise: bool = False,
        plot: Path | None = None,
        whole_trajectory: bool = False,
        labels: bool = True,
    ) -> None:
        self.world = world
        self.whole_trajectory = whole_trajectory
        self.seed = seed
        self.noise = noise
        self.plot = plot
        self._simulation: Simulation | None = None
        self._root_states: dict[str, str] = {}
        #: After every step (`RobotBackend.after_step`): the simulation's own `advance` once
        #: it is built, so a step costs no call of this backend's.
        self.after_step: Callable[[float], None] = self._not_set_up
        #: What the run's records go to (`RobotBackend.on_record`): the labelling, or
        #: nothing (an observer that wants no kind is never called).
        self.on_record: Callable[[RunEvent], None] = self._label if labels else _unheard

    def setup(self) -> None:
        """Build the simulation (the world's floor and obstacle maps)."""
        from ..sim import SensorNoise, Simulation, WorldError

        try:
            self._simulation = Simulation(
                self.world, seed=self.seed, noise=SensorNoise() if self.noise else None,
                dt_ms=STEP_MS, **({"trajectory_max_samples": None} if self.whole_trajectory
                                  else {}),
            )
        except WorldError as error:
            raise BackendError(f"error: {error}") from None
        self.after_step = self._simulation.advance

    @property
    def simulation(self) -> Simulation:
        """The running simulation (after `setup`)."""
        if self._simulation is None:
            raise RuntimeError("SimBackend.setup() has not been called")
        return self._simulation

    @property
    def clock(self) -> Clock:
        simulation = self._simulation  # read by the pacing after every step
        if simulation is None:
            raise RuntimeError("SimBackend.setup() has not been called")
        return simulation.clock

    def bindings(self) -> dict[str, Any]:
        return self.simulation.bindings()

    @wants("transition", "enter", "spawn", "stop", "restart", "update")
    def _label(self, record: RunEvent) -> None:
        """Label the trajectory with the active states of the root instances, from the
        moment a transition is taken (so a blocking ``lrp.sleep`` in the target's onentry
        counts for the target). The label is rebuilt only when a root's state changes:
        most records are of nested instances, or re-enter the state a transition named."""
        if type(record) is not Record:
            if isinstance(record, UpdateResult):
                self._rename(record.renamed)
            return
        path = record.path
        if "/" in path:
            return
        kind = record.kind
        states = self._root_states
        if kind == "transition":
            state = record.target or ""
        elif kind == "enter" or kind == "spawn":  # enter: a root restarted or re-entered
            state = record.state or ""
        elif kind == "stop":
            if states.pop(path, None) is None:
                return
            self._relabel()
            return
        elif kind == "restart" and not path:  # all discarded; the spawns follow
            if states:
                states.clear()
                self._relabel()
            return
        else:
            return
        if states.get(path) != state:
            states[path] = state
            self._relabel()

    def _relabel(self) -> None:
        states = self._root_states
        if len(states) == 1:  # one root machine, as most programs have: no join
            [(path, state)] = states.items()
            label: str | None = f"{path}/{state}"
        else:
            label = ", ".join(f"{path}/{state}" for path, state in states.items()) or None
        self.simulation.set_label(label)

    def _rename(self, renamed: list[tuple[str, str, str]]) -> None:
        """Renamed root machines and states of roots keep their label, under the new name."""
        if not renamed:
            return
        states = self._root_states
        for kind, old, new in renamed:
            if kind == "machine" and old in states:
                states = {new if path == old else path: state for path, state in states.items()}
            elif kind == "state" and old.count("/") == 1:
                machine, state = old.split("/")
                if states.get(machine) == state:
                    states[machine] = new.split("/")[1]
        self._root_states = states
        self._relabel()

    @staticmethod
    def _not_set_up(dt_ms: float) -> None:
        raise RuntimeError("SimBackend.setup() has not been called")

    def distance_mm(self) -> float:
        return self.simulation.distance_mm

    def summary(self) -> list[tuple[str, str]]:
        pose = self.simulation.pose
        heading = (math.degrees(pose.theta) + 180.0) % 360.0 - 180.0
        return [
            ("world", self.simulation.world.name),
            ("simulated time", f"{self.simulation.time_ms / 1000.0:.3f} s"),
            ("distance", f"{self.distance_mm():.1f} mm"),
            ("final pose", f"x={pose.x:.1f} mm, y={pose.y:.1f} mm, "
                           f"heading={heading:.1f} deg"),
        ]

    def close(self) -> None:
        if self.plot is None or self._simulation is None:
            return
        from ..sim.plot import plot_trajectory

        world, samples = self.simulation.world, self.simulation.trajectory()
        try:
            replace_atomically(self.plot, lambda path: plot_trajectory(world, samples, path))
        except OSError as error:
            raise BackendError(f"error: cannot write plot '{self.plot}': "
                               f"{describe_os_error(error)}") from None
        except ValueError as error:
            raise BackendError(f"error: cannot write plot '{self.plot}': {error}") from None
