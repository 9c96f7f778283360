"""The command line composes the layers; only `lrp.cli.simulated` reaches into the simulator."""

from __future__ import annotations

import ast
from pathlib import Path

CLI = Path(__file__).resolve().parents[2] / "src" / "lrp" / "cli"


def imported(path: Path) -> set[str]:
    """Modules a file imports, relative ones written as in the source (``..sim``)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            found.add("." * node.level + (node.module or ""))
    return found


def test_only_the_sim_backend_imports_the_simulator():
    for path in sorted(CLI.glob("*.py")):
        names = imported(path)
        reaches_sim = any(n in ("..sim", "lrp.sim") or n.startswith(("..sim.", "lrp.sim."))
                          for n in names)
        assert reaches_sim == (path.name == "simulated.py"), path.name
        assert not any("ui" in n.split(".") or "bridges" in n.split(".") for n in names)
