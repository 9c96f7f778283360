"""Fixtures for the command-line tests: programs written to a temporary directory."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture
def write(tmp_path: Path):
    """write(text, name="prog.lrp") -> the path of a new file holding `text`."""

    def make(text: str | bytes, name: str = "prog.lrp") -> Path:
        path = tmp_path / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8")
        return path

    return make
