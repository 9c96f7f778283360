"""Commands that only parse and check start without the runtime, the server or the simulator:
`lrp check` is what editors run on a file, so its start-up is part of every check."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp"

PROBE = """
import sys
from lrp.cli import main
try:
    main({args!r}, prog_name="lrp")
except SystemExit:
    pass
heavy = sorted(m for m in ("lrp.runtime", "lrp.sim", "lrp.ui", "lrp.cli.run_command",
                           "lrp.cli.edit_command", "starlette", "numpy") if m in sys.modules)
print("HEAVY", ",".join(heavy))
"""


def heavy_modules(*args: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", PROBE.format(args=list(args))],
                          capture_output=True, text=True, check=True)
    line = next(x for x in done.stdout.splitlines() if x.startswith("HEAVY"))
    return [m for m in line.removeprefix("HEAVY").strip().split(",") if m]


def test_check_and_version_import_neither_the_runtime_nor_the_other_commands():
    assert heavy_modules("check", str(EXAMPLE)) == []
    assert heavy_modules("--version") == []


def test_a_command_is_imported_when_it_is_run():
    assert "lrp.cli.run_command" in heavy_modules("run", "--help")


def test_the_help_still_lists_every_command(tmp_path):
    done = subprocess.run([sys.executable, "-m", "lrp", "--help"], capture_output=True,
                          text=True, check=True)
    for name in ("check", "edit", "graph", "lsp", "replay", "run", "sim-node"):
        assert f"  {name} " in done.stdout
