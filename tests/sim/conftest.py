"""Fixtures for the simulator tests."""

from __future__ import annotations

import pytest

from lrp.sim import Simulation

from .helpers import empty_world


@pytest.fixture
def empty() -> Simulation:
    """A simulation in an empty 3 m arena, the robot in the middle facing +x."""
    return Simulation(empty_world())
