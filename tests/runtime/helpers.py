"""Small helpers shared by the runtime tests."""

from __future__ import annotations

import lrp


def kinds(interpreter: lrp.Interpreter) -> list[str]:
    """The kinds of the interpreter's notifications, oldest first."""
    return [notification.kind for notification in interpreter.notifications]


def only(interpreter: lrp.Interpreter, kind: str) -> lrp.Notification:
    """The one notification of `kind` (fails if there are none or several)."""
    found = [n for n in interpreter.notifications if n.kind == kind]
    assert len(found) == 1, f"expected one {kind!r} notification, got {interpreter.notifications}"
    return found[0]


def steps(interpreter: lrp.Interpreter, count: int) -> None:
    for _ in range(count):
        interpreter.step()
