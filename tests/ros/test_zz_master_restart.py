"""ROS 1: a master killed and started again; lrp's node registers again by itself (its
publishers, subscriptions and action clients).

Last in the session (it restarts the session's master), hence the file name.
"""

from __future__ import annotations

import pytest

from .conftest import VERSION, RosMaster, wait_until

pytestmark = [pytest.mark.ros1,
              pytest.mark.skipif(VERSION != 1, reason="the master is ROS 1's")]


def test_subscriptions_publications_and_action_clients_resume_after_a_master_restart(
        ros, peer, backend):
    first = peer("publish", "/restart_sensor", "7")
    server = peer("count", "/restart_count")
    sub = ros.subscriber("/restart_sensor", "std_msgs/Int32")
    pub = ros.publisher("/restart_cmd", "geometry_msgs/Twist")
    action = ros.action("/restart_count", "actionlib/TestAction", timeout=20)
    wait_until(lambda: sub.value is not None and sub.value.data == 7, what="the first value")
    action.send(goal=2)
    wait_until(lambda: action.done, what="a goal before the restart")
    assert (action.status, action.result.result) == ("succeeded", 20)
    reconnects = backend.transport.reconnects
    master = RosMaster.current
    assert master is not None
    master.stop()
    first.finish()
    server.finish()
    master.start()
    wait_until(lambda: backend.transport.reconnects > reconnects,
               what="lrp to register with the new master")
    peer("publish", "/restart_sensor", "8")  # a peer that came back
    wait_until(lambda: sub.value.data == 8, what="values from the new publisher")
    echo = peer("echo", "/restart_cmd")

    def reached() -> bool:
        pub.publish(linear={"x": 3.0})
        return echo.lines.qsize() > 0

    wait_until(reached, what="a publication after the restart")
    assert echo.json_line()["linear"] == [3.0, 0.0, 0.0]
    peer("count", "/restart_count")  # an action server that came back
    action.send(goal=3)
    wait_until(lambda: action.done, what="a goal after the restart")
    assert (action.status, action.result.result) == ("succeeded", 30)
