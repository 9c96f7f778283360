"""Determinism: the same world, program and seed give the same run, with or without noise."""

from __future__ import annotations

from lrp.sim import Sample, SensorNoise, Simulation


def _edge_follow(simulation: Simulation, steps: int = 1500) -> tuple[tuple[Sample, ...], list[int]]:
    """A scripted controller that follows the line's edge; returns the trajectory and readings."""
    devices = simulation.bindings()
    readings = []
    for _ in range(steps):
        reading = devices["light"].read()
        readings.append(reading)
        if devices["bumper"].is_pressed():
            devices["motors"].backward(1)
        elif reading < 128:
            devices["leftmotor"].forward(1)
        else:
            devices["rightmotor"].forward(1)
        simulation.clock.advance(10)
    return simulation.trajectory(), readings


def test_same_world_and_seed_give_identical_trajectories() -> None:
    first = _edge_follow(Simulation("line", seed=7))
    second = _edge_follow(Simulation("line", seed=7))
    assert first == second
    assert len({(s.x, s.y) for s in first[0]}) > 100  # it really moved


def test_noise_with_a_seed_is_reproducible_and_differs_from_no_noise() -> None:
    noise = SensorNoise(light=6.0)
    noisy = _edge_follow(Simulation("line", seed=11, noise=noise))
    again = _edge_follow(Simulation("line", seed=11, noise=noise))
    clean = _edge_follow(Simulation("line", seed=11))
    other_seed = _edge_follow(Simulation("line", seed=12, noise=noise))
    assert noisy == again
    assert noisy[1] != clean[1] and noisy[0] != clean[0]
    assert noisy[1] != other_seed[1]


def test_observing_does_not_change_a_noisy_run() -> None:
    noise = SensorNoise(light=6.0, range=3.0)
    watched = Simulation("line", seed=5, noise=noise)
    unwatched = Simulation("line", seed=5, noise=noise)
    light_w, light_u = watched.bindings()["light"], unwatched.bindings()["light"]
    for _ in range(20):
        watched.observe()
        assert light_w.read() == light_u.read()
