from __future__ import annotations

import signal
from pathlib import Path

import pytest

from .helpers import ROOT, start_server

LINE_FOLLOWER = (ROOT / "examples" / "line_follower.lrp").read_text()

COUNTER = """\
(var count := [0])
(var limit := [5])
(machine counter
  (var n := [0])
  (state counting (running [n = n + 1; count = count + 1]))
  (state other)
  (on never counting -> other)
  (event never [False]))
(spawn counter counting)
"""


@pytest.fixture
def program_file(tmp_path: Path) -> Path:
    path = tmp_path / "counter.lrp"
    path.write_text(COUNTER)
    return path


@pytest.fixture
def server(program_file: Path):
    running = start_server(program_file, "--delay", "1")
    yield running
    assert running.stop(signal.SIGTERM) == 0


@pytest.fixture(scope="module")
def shared_server(tmp_path_factory):
    """One server for tests that only look (security, protocol errors)."""
    path = tmp_path_factory.mktemp("shared") / "counter.lrp"
    path.write_text(COUNTER)
    running = start_server(path, "--delay", "1")
    yield running
    assert running.stop(signal.SIGTERM) == 0
