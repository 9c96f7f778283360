"""Trajectory plots, and the simulator's place in the layers (standalone, matplotlib lazy)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from lrp.sim import Simulation
from lrp.sim.plot import plot_trajectory

SIM_PACKAGE = Path(__file__).resolve().parents[2] / "src" / "lrp" / "sim"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _drive_a_little() -> Simulation:
    simulation = Simulation("line")
    devices = simulation.bindings()
    simulation.set_label("moving")
    devices["motors"].forward(100)
    simulation.advance(1000)
    simulation.set_label("looking")
    devices["rightmotor"].forward(30)
    simulation.advance(500)
    return simulation


def test_plot_trajectory_writes_a_png_coloured_by_sample_labels(tmp_path: Path) -> None:
    simulation = _drive_a_little()
    out = plot_trajectory(simulation.world, simulation.trajectory(), tmp_path / "run.png",
                          title="a short run", marks=[(1500.0, 400.0, "t-looking")])
    assert out == tmp_path / "run.png"
    assert out.read_bytes()[:8] == PNG_MAGIC


def test_plot_trajectory_takes_labels_from_the_caller(tmp_path: Path) -> None:
    simulation = _drive_a_little()
    samples = simulation.trajectory()
    labels = ["a" if s.t_ms < 700 else "b" for s in samples]
    out = plot_trajectory(simulation.world, samples, tmp_path / "labels.png", labels=labels)
    assert out.read_bytes()[:8] == PNG_MAGIC
    with pytest.raises(ValueError, match="one per sample"):
        plot_trajectory(simulation.world, samples, tmp_path / "bad.png", labels=labels[1:])


@pytest.mark.parametrize("world", ["oval", "maze"])
def test_plot_draws_every_built_in_world(tmp_path: Path, world: str) -> None:
    simulation = Simulation(world)
    out = plot_trajectory(simulation.world, simulation.trajectory(), tmp_path / f"{world}.png")
    assert out.read_bytes()[:8] == PNG_MAGIC


def _imports(path: Path) -> set[str]:
    """Absolute module names a source file imports (relative imports resolved within lrp.sim)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            names.add(f"lrp.sim.{node.module}" if node.level else str(node.module))
    return names


def test_the_simulator_imports_only_itself_the_stdlib_numpy_and_shapely() -> None:
    allowed_third_party = {"numpy", "shapely"}
    for path in sorted(SIM_PACKAGE.glob("*.py")):
        for name in _imports(path):
            top = name.split(".")[0]
            if name.startswith("lrp."):
                assert name.startswith("lrp.sim."), f"{path.name} imports {name}"
            elif top == "matplotlib":
                assert path.name == "plot.py", f"{path.name} imports matplotlib"
            else:
                assert top in sys.stdlib_module_names or top in allowed_third_party, (
                    f"{path.name} imports {name}")


def test_importing_lrp_sim_does_not_import_matplotlib() -> None:
    probe = "import sys, lrp.sim; sys.exit('matplotlib' in sys.modules)"
    source_root = str(SIM_PACKAGE.parents[1])
    result = subprocess.run([sys.executable, "-c", probe], env={"PYTHONPATH": source_root},
                            capture_output=True, timeout=60, check=False)
    assert result.returncode == 0, result.stderr.decode()
