"""The paper's line follower, run by the real interpreter on the `line` world, does its task.

It follows the line to the first box, bump-turns, follows the line back and ends at the
second box, within 600 s of simulated time, never straying from the line for long.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import shapely

import lrp
from lrp.sim import Pose, Sample, SensorNoise, Simulation
from lrp.sim.plot import plot_trajectory

PROGRAM = Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp"
STEP_MS = 10.0
LIMIT_MS = 600_000.0
#: How far (mm) the light sensor may stray from the centreline, and for how long (ms) at most.
#: The line is 20 mm wide and the spot 5 mm in radius, so at 25 mm the sensor sees bare floor.
STRAY_MM = 25.0
STRAY_LIMIT_MS = 2000.0


@dataclass
class Run:
    """The outcome of one acceptance run."""

    simulation: Simulation
    interpreter: lrp.Interpreter
    transitions: list[tuple[str, float, Pose]] = field(default_factory=list)


def _run(noise: SensorNoise | None = None, seed: int = 0) -> Run:
    simulation = Simulation("line", noise=noise, seed=seed)
    interpreter = lrp.Interpreter(PROGRAM.read_text("utf-8"), bindings=simulation.bindings(),
                                  clock=simulation.clock, filename=str(PROGRAM))
    run = Run(simulation, interpreter)

    def watch(record: object) -> None:
        # Transitions are reported before the target's onentry runs, so the bump-turn's
        # blocking lrp.sleep(2) is already labelled "bumpturn" in the trajectory.
        if isinstance(record, lrp.Record) and record.kind == "transition":
            if record.path == "follower":
                run.transitions.append((str(record.name), record.time, simulation.pose))
                simulation.set_label(record.target)

    interpreter.subscribe(watch)
    simulation.set_label(interpreter.active_states()[0].split("/")[-1])
    while simulation.time_ms < LIMIT_MS and "follower/end" not in interpreter.active_states():
        interpreter.step()
        simulation.clock.advance(STEP_MS)
    return run


@pytest.fixture(scope="module")
def clean_run() -> Run:
    return _run()


def _names(run: Run) -> list[str]:
    return [name for name, _, _ in run.transitions]


def test_it_bump_turns_at_the_first_box_and_ends_at_the_second(clean_run: Run) -> None:
    names = _names(clean_run)
    assert names.count("t-bumpturn") == 1 and names.count("t-end") == 1
    assert names.index("t-bumpturn") < names.index("t-end") == len(names) - 1
    assert names[names.index("t-bumpturn") + 1] == "t-bumplook"
    assert clean_run.interpreter.active_states() == ["follower/end"]
    assert clean_run.simulation.time_ms < LIMIT_MS
    # no problems; a slow-block warning only says the machine's wall clock was loaded
    assert [n for n in clean_run.interpreter.notifications if n.kind != "slow-block"] == []


def test_the_bumps_are_at_the_far_box_first_then_the_near_one(clean_run: Run) -> None:
    world = clean_run.simulation.world
    boxes = [shapely.Polygon(box.corners()) for box in world.boxes]
    poses = {name: pose for name, _, pose in clean_run.transitions}
    radius = world.robot.body_radius
    for name, box in (("t-bumpturn", boxes[1]), ("t-end", boxes[0])):
        pose = poses[name]
        assert box.distance(shapely.Point(pose.x, pose.y)) == pytest.approx(radius, abs=0.6)


def _longest_stray_ms(samples: tuple[Sample, ...], run: Run) -> tuple[float, float]:
    """The longest time the light sensor was over STRAY_MM from the line, and the axle's worst."""
    world = run.simulation.world
    centreline = shapely.LineString(world.lines[0].path())
    offset = world.robot.light_offset
    xs = np.array([s.x for s in samples])
    ys = np.array([s.y for s in samples])
    thetas = np.array([s.theta for s in samples])
    sensor = shapely.points(xs + offset * np.cos(thetas), ys + offset * np.sin(thetas))
    away = shapely.distance(centreline, sensor) > STRAY_MM
    longest = current = 0
    for stray in away:
        current = current + 1 if stray else 0
        longest = max(longest, current)
    axle = float(shapely.distance(centreline, shapely.points(xs, ys)).max())
    return longest * run.simulation.dt_ms, axle


def test_it_never_strays_from_the_line_for_long(clean_run: Run) -> None:
    stray_ms, axle_mm = _longest_stray_ms(clean_run.simulation.trajectory(), clean_run)
    assert stray_ms <= STRAY_LIMIT_MS
    assert axle_mm < 2 * STRAY_MM


def test_it_also_copes_with_sensor_noise() -> None:
    run = _run(noise=SensorNoise(light=3.0), seed=1)
    names = _names(run)
    assert names.count("t-bumpturn") == 1 and names[-1] == "t-end"
    stray_ms, _ = _longest_stray_ms(run.simulation.trajectory(), run)
    assert stray_ms <= STRAY_LIMIT_MS


def test_it_plots_the_trajectory_coloured_by_state(clean_run: Run, tmp_path: Path) -> None:
    samples = clean_run.simulation.trajectory()
    labels = {s.label for s in samples}
    assert {"moving", "looking", "bumpturn", "end"} <= labels
    turning = [s for s in samples if s.label == "bumpturn"]
    assert turning[-1].t_ms - turning[0].t_ms >= 2000  # the lrp.sleep(2) of its onentry
    out = plot_trajectory(clean_run.simulation.world, samples, tmp_path / "follower.png",
                          title="line follower")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert math.isfinite(samples[-1].x)


def test_its_trajectory_is_the_golden_one(clean_run: Run) -> None:
    """Bit for bit the run the simulator made before its fast paths (see
    `test_golden_trajectories`): 10,975 samples, digest of every (t, x, y, theta)."""
    from .test_golden_trajectories import digest

    samples = clean_run.simulation.trajectory()
    assert len(samples) == 10975
    assert tuple(samples[-1])[:4] == (109740.0, 350.4883278521836, 338.98617300373354,
                                      -3.173008580125683)
    assert digest(samples) == "a7092b00c53376a4"
