"""Layers import one way: language -> runtime -> (sim, ui, bridges), composed by cli.

The core (language, runtime) is standard library only."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "lrp"


def imports_of(path: Path) -> set[str]:
    """Absolute names of the modules a file imports (relative imports resolved)."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                found.add(".".join(base + ([node.module] if node.module else [])))
            else:
                found.add(node.module or "")
    return found


def files_of(layer: str) -> list[Path]:
    return sorted((PACKAGE / layer).rglob("*.py"))


@pytest.mark.parametrize(
    ("layer", "allowed"),
    [("language", {"lrp.language"}), ("runtime", {"lrp.language", "lrp.runtime"})],
)
def test_core_layers_use_only_the_standard_library_and_lower_layers(layer, allowed):
    assert files_of(layer)
    for path in files_of(layer):
        for name in imports_of(path):
            top = name.split(".")[0]
            if top == "lrp":
                assert any(name == a or name.startswith(a + ".") for a in allowed), (path, name)
            else:
                assert top in sys.stdlib_module_names or top == "__future__", (path, name)


def test_simulator_does_not_import_the_command_line_or_ui():
    for path in files_of("sim"):
        for name in imports_of(path):
            assert not name.startswith(("lrp.cli", "lrp.ui", "lrp.bridges")), (path, name)


def test_ui_uses_only_the_core_never_the_simulator_or_the_command_line():
    assert files_of("ui")
    for path in files_of("ui"):
        for name in imports_of(path):
            assert not name.startswith(("lrp.cli", "lrp.sim", "lrp.bridges")), (path, name)
