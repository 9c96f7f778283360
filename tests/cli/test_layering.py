"""The command line composes the layers language -> runtime -> (sim, ui, bridges): it may
import all of them, but only `lrp.cli.simulated` reaches into the simulator."""

from __future__ import annotations

import ast
from pathlib import Path

CLI = Path(__file__).resolve().parents[2] / "src" / "lrp" / "cli"
LAYERS = {"language", "runtime", "sim", "ui", "bridges", "cli"}


def imported(path: Path) -> set[str]:
    """Modules a file imports, relative ones written as in the source (``..sim``)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            found.add("." * node.level + (node.module or ""))
    return found


def layer_of(name: str) -> str | None:
    """The lrp layer an import names (``..sim.world`` -> ``sim``), None for other modules."""
    if name.startswith("lrp."):
        parts = name.split(".")[1:]
    elif name.startswith(".."):
        parts = name.lstrip(".").split(".")
    elif name.startswith("."):
        return "cli"
    else:
        return None
    return parts[0] if parts and parts[0] in LAYERS else None


def test_only_the_sim_backend_imports_the_simulator():
    for path in sorted(CLI.glob("*.py")):
        layers = {layer_of(name) for name in imported(path)}
        assert ("sim" in layers) == (path.name == "simulated.py"), path.name


def test_the_command_line_may_compose_every_layer():
    seen: set[str] = set()
    for path in sorted(CLI.glob("*.py")):
        seen |= {layer for name in imported(path) if (layer := layer_of(name))}
    assert seen <= LAYERS
    assert {"language", "runtime", "sim"} <= seen
