"""Fixtures of the runtime tests: `tier`, which runs a test twice, with every state's step
compiled at its first run and with every step interpreted (runtime/compiled.py: a state is
interpreted for its first `COLD_STEPS` runs), so the rules the compiled steps keep are
checked for both ways of running a step."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from lrp.runtime import compiled


@pytest.fixture(params=["compiled", "interpreted"])
def tier(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """Every state's step compiled at its first run ("compiled"), or never ("interpreted")."""
    monkeypatch.setattr(compiled, "COLD_STEPS", 0 if request.param == "compiled" else 10**9)
    yield request.param
