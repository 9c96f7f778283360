"""The backend seam: the registry chooses by name, and `setup()` failing is one clear line."""

from __future__ import annotations

import subprocess
import sys

import pytest

import lrp
from lrp.cli import backends, run_command
from lrp.cli.run_command import RunOptions
from lrp.cli.runner import no_pacing
from lrp.runtime.backend import BackendError, HeadlessBackend
from lrp.runtime.pacing import Pacing

from .helpers import BLINK, invoke


def test_the_registry_holds_the_headless_interpreter_and_the_simulator():
    assert {"headless", "sim"} <= set(backends.backend_names())
    assert RunOptions(file="x.lrp").backend == "headless"
    assert RunOptions(file="x.lrp", sim_world="line").backend == "sim"
    choice = backends.choose("headless", RunOptions(file="x.lrp", clock="manual"), None)
    assert isinstance(choice.backend, HeadlessBackend)
    assert isinstance(choice.pacer, Pacing) and choice.pacer.pace(0.0) == 0.0


def test_an_unknown_backend_name_lists_the_known_ones():
    with pytest.raises(BackendError, match="no backend 'gazebo' \\(known: headless, sim"):
        backends.choose("gazebo", RunOptions(file="x.lrp"), None)


def test_a_name_cannot_be_registered_twice():
    with pytest.raises(ValueError, match="already registered"):
        backends.register("sim")(lambda options, plot: None)  # type: ignore[arg-type,return-value]


def test_the_simulator_builds_its_world_in_setup_not_in_construction():
    choice = backends.choose("sim", RunOptions(file="x.lrp", sim_world="line"), None)
    with pytest.raises(RuntimeError, match="setup"):
        choice.backend.clock  # noqa: B018
    choice.backend.setup()
    assert choice.backend.clock.now() == 0.0
    assert "light" in choice.backend.bindings()
    choice.backend.close()


class Unreachable:
    """A backend whose robot is not there."""

    def __init__(self) -> None:
        self.clock = lrp.ManualClock()
        self.closed = 0

    def setup(self) -> None:
        raise BackendError("error: robot 'r2' is not reachable: start it first")

    def bindings(self) -> dict[str, object]:
        raise AssertionError("bindings() read after a failed setup()")

    def on_record(self, event: object) -> None:
        pass

    def after_step(self, dt_ms: float) -> None:
        raise AssertionError("stepped after a failed setup()")

    def summary(self) -> list[tuple[str, str]]:
        return []

    def close(self) -> None:
        self.closed += 1


def test_a_failed_setup_is_one_line_exit_status_2_and_still_closes(write, monkeypatch):
    robot = Unreachable()
    monkeypatch.setattr(run_command, "make_backend", lambda *args: (robot, 10.0, no_pacing()))
    result = invoke("run", write(BLINK), "--ticks", "2")
    assert result.exit_code == 2
    assert result.stderr == "error: robot 'r2' is not reachable: start it first\n"
    assert robot.closed == 1


def test_the_device_protocols_load_neither_numpy_nor_shapely():
    code = ("import sys, lrp.runtime.devices, lrp.runtime.backend; "
            "print(sorted(m for m in ('numpy', 'shapely', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_the_simulator_still_offers_the_devices_under_their_old_names():
    from lrp.runtime import devices
    from lrp.sim import Pose, Wheel
    from lrp.sim import devices as sim_devices

    assert sim_devices.Motor is devices.Motor
    assert Pose is devices.Pose and Wheel is devices.Wheel
