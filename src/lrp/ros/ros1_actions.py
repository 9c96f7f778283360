"""ROS 1 actions for `lrp.ros.actions.Action`: actionlib's SimpleActionClient (Debian's
``python3-actionlib``) behind the same small interface as the ROS 2 client.

actionlib calls back on rospy's threads; the callbacks only pass the new status, result or
feedback to `report`, which stores it under the Action's lock. No LRP code runs there.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..runtime.backend import BackendError

# actionlib_msgs/GoalStatus terminal states -> lrp's status names
_STATUS = {2: "canceled", 3: "succeeded", 4: "aborted", 5: "rejected", 8: "canceled",
           9: "aborted"}


def _import_actionlib() -> Any:
    try:
        import actionlib
    except ImportError:
        raise BackendError("error: ROS 1 actions need actionlib; install it with: apt-get "
                           "install -y --no-install-recommends python3-actionlib "
                           "python3-actionlib-msgs") from None
    return actionlib


class ActionlibClient:
    """One SimpleActionClient (one goal at a time, as `Action` tracks)."""

    def __init__(self, name: str, cls: type) -> None:
        self.name = name
        self._client = _import_actionlib().SimpleActionClient(name, cls)

    def send(self, goal: Any, report: Callable[..., None], timeout: float) -> Any:
        import rospy

        if not self._client.wait_for_server(rospy.Duration.from_sec(timeout)):
            raise TimeoutError(f"no server for action {self.name} (waited {timeout:g} s)")

        def done(state: int, result: Any) -> None:
            report(status=_STATUS.get(state, f"status {state}"), result=result)

        self._client.send_goal(goal, done_cb=done,
                               active_cb=lambda: report(status="accepted"),
                               feedback_cb=lambda feedback: report(feedback=feedback))
        return self._client

    def cancel(self, token: Any) -> None:
        self._client.cancel_goal()

    def destroy(self) -> None:
        self._client.stop_tracking_goal()
        self._client.action_client.stop()  # unregisters its two publishers, three subscribers
