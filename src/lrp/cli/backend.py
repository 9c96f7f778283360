"""The robot-backend seam of `lrp run`, which now lives in `lrp.runtime.backend`.

Kept so that older imports (``from lrp.cli.backend import RobotBackend``) still work; the
registry that chooses a backend by name is `lrp.cli.backends`.
"""

from ..runtime.backend import BackendError, HeadlessBackend, RobotBackend, RunEvent

__all__ = ["BackendError", "HeadlessBackend", "RobotBackend", "RunEvent"]
