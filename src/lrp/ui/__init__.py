"""The live environment's server (`lrp edit`): one run, served to browser pages.

The outer layer of language -> runtime -> (sim, ui, bridges): it drives a
`lrp.runtime.runner.Runner` and never reaches into the interpreter's internals. The page is
the built bundle in `static/` (sources in `frontend/`); the wire protocol is documented in
docs/protocol.md.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

PROTOCOL_VERSION = 1


def static_root() -> Path:
    """The folder of the page's files inside the installed package (the only folder the
    server serves files from)."""
    return Path(str(resources.files(__name__) / "static")).resolve()


__all__ = ["PROTOCOL_VERSION", "static_root"]
