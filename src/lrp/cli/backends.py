"""The registry of robot backends that ``lrp run`` can drive, chosen by name.

Each entry turns the run's options into a backend (constructed, not yet set up), the
backend time per step, and how wall time is paced. The headless interpreter and the
simulator are registered here; ROS bridges register the same way. Heavy modules (the
simulator, ROS) are imported only inside their factory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..runtime.backend import BackendError, HeadlessBackend, RobotBackend
from ..runtime.pacing import Pacer
from .runner import fixed_delay, no_pacing, real_time_factor

if TYPE_CHECKING:
    from .run_command import RunOptions

DEFAULT_DELAY_MS = 10.0


@dataclass(frozen=True, slots=True)
class BackendChoice:
    """A constructed backend, its time per interpretation step (ms), and its pacing."""

    backend: RobotBackend
    step_ms: float
    pacer: Pacer


Factory = Callable[["RunOptions", "Path | None"], BackendChoice]

_FACTORIES: dict[str, Factory] = {}


def register(name: str) -> Callable[[Factory], Factory]:
    """Register `factory` as the backend called `name` (a decorator)."""

    def add(factory: Factory) -> Factory:
        if name in _FACTORIES:
            raise ValueError(f"a backend called {name!r} is already registered")
        _FACTORIES[name] = factory
        return factory

    return add


def backend_names() -> tuple[str, ...]:
    """The registered backends, in registration order."""
    return tuple(_FACTORIES)


def choose(name: str, options: RunOptions, plot: Path | None) -> BackendChoice:
    """Construct backend `name` for `options`; `BackendError` if its arguments are bad."""
    try:
        factory = _FACTORIES[name]
    except KeyError:
        raise BackendError(f"error: no backend '{name}' (known: "
                           f"{', '.join(backend_names())})") from None
    return factory(options, plot)


def pacer_for(speed: float | None) -> Pacer:
    """Wall-time pacing for a simulated time factor (None: real time, inf: no waiting)."""
    speed = 1.0 if speed is None else speed
    return real_time_factor(speed)


@register("headless")
def _headless(options: RunOptions, plot: Path | None) -> BackendChoice:
    delay = DEFAULT_DELAY_MS if options.delay is None else options.delay
    if options.clock == "manual":
        return BackendChoice(HeadlessBackend(manual=True), delay or DEFAULT_DELAY_MS, no_pacing())
    return BackendChoice(HeadlessBackend(), delay, fixed_delay(delay))


@register("sim")
def _simulator(options: RunOptions, plot: Path | None) -> BackendChoice:
    from . import simulated

    world = simulated.choose_world(options.sim_world, options.world_file)
    backend = simulated.SimBackend(
        world, seed=options.seed or 0, noise=options.noise or options.seed is not None,
        plot=plot, labels=plot is not None,  # the labels are only ever drawn
        # A bounded run that is plotted keeps every sample; any other is bounded in memory.
        whole_trajectory=plot is not None and (
            options.ticks is not None or options.duration is not None
            or options.until is not None),
    )
    return BackendChoice(backend, simulated.STEP_MS, pacer_for(options.speed))


def _ros(version: int) -> Factory:
    def factory(options: RunOptions, plot: Path | None) -> BackendChoice:
        from ..ros.backend import RosBackend, RosPacer
        from .ros_args import sim_time_in

        passed = options.ros_args if version == 2 else options.remaps
        backend = RosBackend(
            version, node_name=options.node_name or "lrp", namespace=options.namespace or "",
            ros_args=passed, use_sim_time=options.use_sim_time or sim_time_in(options.ros_args),
        )
        delay = DEFAULT_DELAY_MS if options.delay is None else options.delay
        return BackendChoice(backend, delay, RosPacer(backend, delay))

    return factory


register("ros2")(_ros(2))
register("ros1")(_ros(1))
