"""Golden trajectories: the simulator's fast paths reproduce, bit for bit, the runs it made
before they existed (plain-float integration, tiled light lookups, the obstacle index).

Each digest is of the repr of every (t, x, y, theta) sample, taken from the simulator as it was
before its per-step cost was cut; a change that alters a trajectory, even by rounding, fails
here and has to be justified (and the digest renewed) in its commit. The distances are the
sums the trajectory made of its samples before the simulation summed them itself.
"""

from __future__ import annotations

import hashlib
import random

from lrp.sim import Sample, Simulation

from .helpers import edge_follow


def digest(samples: tuple[Sample, ...]) -> str:
    return hashlib.sha256(repr([tuple(s)[:4] for s in samples]).encode()).hexdigest()[:16]


def edge_follower(steps: int = 3000) -> tuple[tuple[Sample, ...], list[int], float]:
    """The edge follower of `helpers`, long enough to push into the far box (with the
    distance travelled)."""
    simulation = Simulation("line", trajectory_max_samples=None)
    return (*edge_follow(simulation, steps), simulation.distance_mm)


def wander(world: str, steps: int, seed: int) -> tuple[tuple[Sample, ...], list[object], float]:
    """Random driving that keeps bumping into walls, reading every sensor, with odd time
    slices (not only whole physics substeps); with the distance travelled."""
    simulation = Simulation(world, seed=seed, trajectory_max_samples=None)
    devices = simulation.bindings()
    rng = random.Random(seed)
    readings: list[object] = []
    for _ in range(steps):
        distance, pressed = devices["range"].read(), devices["bumper"].is_pressed()
        readings.append((pressed, devices["light"].read()))
        if pressed or distance < 30:
            devices["motors"].backward(5)
            devices["rightmotor"].backward(rng.uniform(20, 80))
            devices["leftmotor"].forward(rng.uniform(20, 80))
        elif rng.random() < 0.3:
            devices["motors"].forward(rng.uniform(1, 15))
        elif rng.random() < 0.1:
            devices["leftmotor"].forward(rng.uniform(1, 10))
        simulation.clock.advance(rng.choice([10, 10, 10, 3.3, 25]))
    return simulation.trajectory(), readings, simulation.distance_mm


def test_the_edge_follower_and_its_push_into_the_box_are_unchanged() -> None:
    samples, readings, distance = edge_follower()
    assert len(samples) == 3001
    assert tuple(samples[-1])[:4] == (30000.0, 1242.1032099815582, 1207.5862741233532,
                                      0.25132741228718336)
    assert digest(samples) == "e1ca105ad40efa68"
    assert hashlib.sha256(repr(readings).encode()).hexdigest()[:16] == "80df37b065aeb52b"
    assert distance == 1499.9845787906647  # (summed as samples are taken, since 2026-12-21)


def test_wandering_through_the_maze_is_unchanged() -> None:
    samples, _, distance = wander("maze", 3000, seed=3)
    assert len(samples) == 3454
    assert tuple(samples[-1])[:4] == (34530.0, 145.87888554270964, 1148.5651715817137,
                                      -33.826404944157616)
    assert digest(samples) == "d33649738404fee4"
    assert distance == 1086.0292991645933
