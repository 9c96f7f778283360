"""Determinism: the same world, program and seed give the same run, with or without noise."""

from __future__ import annotations

from lrp.sim import SensorNoise, Simulation

from .helpers import edge_follow

STEPS = 1500


def test_same_world_and_seed_give_identical_trajectories() -> None:
    first = edge_follow(Simulation("line", seed=7), STEPS)
    second = edge_follow(Simulation("line", seed=7), STEPS)
    assert first == second
    assert len({(s.x, s.y) for s in first[0]}) > 100  # it really moved


def test_noise_with_a_seed_is_reproducible_and_differs_from_no_noise() -> None:
    noise = SensorNoise(light=6.0)
    noisy = edge_follow(Simulation("line", seed=11, noise=noise), STEPS)
    again = edge_follow(Simulation("line", seed=11, noise=noise), STEPS)
    clean = edge_follow(Simulation("line", seed=11), STEPS)
    other_seed = edge_follow(Simulation("line", seed=12, noise=noise), STEPS)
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
