"""Simulated time: the clock the interpreter uses moves the world, in aligned physics substeps."""

from __future__ import annotations

import pytest

from lrp.runtime.clock import Clock
from lrp.sim import Simulation

from .helpers import empty_world


def test_sim_clock_satisfies_the_interpreter_clock_protocol(empty: Simulation) -> None:
    assert isinstance(empty.clock, Clock)


def test_clock_sleep_advances_the_world_while_the_caller_is_blocked(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(150)
    empty.clock.sleep(2000)
    assert empty.clock.now() == 2000.0
    assert empty.pose.x == pytest.approx(1650.0)


def test_clock_advance_is_the_same_as_sleep() -> None:
    asleep, advanced = Simulation(empty_world()), Simulation(empty_world())
    for simulation in (asleep, advanced):
        simulation.bindings()["leftmotor"].forward(70)
    asleep.clock.sleep(400)
    advanced.clock.advance(400)
    assert asleep.pose == advanced.pose
    assert asleep.trajectory() == advanced.trajectory()


def test_a_sample_is_recorded_at_every_substep_boundary(empty: Simulation) -> None:
    empty.advance(35)
    assert [s.t_ms for s in empty.trajectory()] == [0.0, 10.0, 20.0, 30.0]
    empty.advance(5)
    assert [s.t_ms for s in empty.trajectory()][-1] == 40.0


def test_fractional_advances_add_up_to_the_same_world() -> None:
    whole, pieces = Simulation(empty_world()), Simulation(empty_world())
    for simulation in (whole, pieces):
        devices = simulation.bindings()
        devices["rightmotor"].forward(80)
        devices["leftmotor"].forward(30)
    whole.advance(1000)
    for _ in range(270):
        pieces.advance(3.7)
    pieces.advance(1000 - 270 * 3.7)
    assert pieces.clock.now() == pytest.approx(1000.0)
    assert [s.t_ms for s in pieces.trajectory()] == [s.t_ms for s in whole.trajectory()]
    assert pieces.pose == pytest.approx(whole.pose, abs=1e-9)


def test_time_cannot_go_backwards(empty: Simulation) -> None:
    with pytest.raises(ValueError, match="cannot advance"):
        empty.clock.advance(-1)
    with pytest.raises(ValueError, match="cannot advance"):
        empty.advance(float("nan"))


def test_zero_advance_changes_nothing(empty: Simulation) -> None:
    empty.bindings()["motors"].forward(10)
    empty.advance(0)
    assert empty.clock.now() == 0.0
    assert len(empty.trajectory()) == 1


def test_the_substep_is_configurable() -> None:
    simulation = Simulation(empty_world(), dt_ms=2.5)
    simulation.advance(10)
    assert [s.t_ms for s in simulation.trajectory()] == [0.0, 2.5, 5.0, 7.5, 10.0]
    with pytest.raises(ValueError, match="dt_ms"):
        Simulation(empty_world(), dt_ms=0)
