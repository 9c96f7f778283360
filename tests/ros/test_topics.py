"""LRP programs on real ROS (2 or 1, one per invocation): topics, services, actions, bad input.

Peers are separate processes using plain rclpy/rospy (tests/ros/peer.py). Messages can be
lost while two ends are still matching, so programs publish continuously and the tests wait
for the effect (with generous timeouts), never for a fixed time.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from .conftest import VERSION, lrp_args, ros_flag, step_until, wait_until

pytestmark = [pytest.mark.ros2, pytest.mark.ros1]


def notifications(run: Any) -> str:
    """Every notification of `run`, for a failing assertion's message."""
    return "; ".join(f"{n.kind} ({n.severity}) at {n.line}:{n.column}: {n.message}"
                     for n in run.notifications)


TWIST = """
(var cmd := [ros.publisher("/cmd_vel", "geometry_msgs/Twist")])
(machine m (state go (running [cmd.publish(linear={"x": 0.2}, angular={"z": -0.5})])))
(spawn m go)
"""

SENSOR = """
(var light := [ros.subscriber("/light", "std_msgs/msg/Int32")])
(machine m
  (state go)
  (state stop)
  (event dark [light.value is not None and light.value.data < 100])
  (on dark go -> stop t-dark))
(spawn m go)
"""


def test_a_twist_published_by_lrp_reaches_another_process_with_its_fields(peer, spawn, write):
    echo = peer("echo", "/cmd_vel")
    run = spawn(*lrp_args("run", write(TWIST), ros_flag(), "--duration", "60", "-q"))
    received = echo.json_line()
    assert received == {"linear": [0.2, 0.0, 0.0], "angular": [0.0, 0.0, -0.5]}
    run.finish()


def test_sensor_values_from_another_process_fire_an_lrp_event(peer, spawn, write, tmp_path):
    peer("publish", "/light", "42")
    trace = tmp_path / "trace.jsonl"
    run = spawn(*lrp_args("run", write(SENSOR), ros_flag(), "--until", "m/stop",
                          "--duration", "60", "--trace", str(trace), "-q"))
    assert run.wait() == 0, run.stderr
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert [r["name"] for r in records if r["kind"] == "transition"] == ["t-dark"]
    assert "m/stop became active" in run.stderr


def test_a_subscriber_counts_messages_and_ages_them(peer, ros):
    peer("publish", "/aging", "7")
    sub = ros.subscriber("/aging", "std_msgs/Int32")
    assert sub.value is None and sub.count == 0 and math.isinf(sub.age)
    wait_until(lambda: sub.count >= 3, what="three messages")
    assert sub.value.data == 7 and 0 <= sub.age < math.inf


SERVICE = {
    2: ('ros.call("/double", "test_msgs/srv/BasicTypes", int32_value=21, string_value="hi", '
        'timeout=20)', lambda r: (r.int32_value, r.string_value) == (42, "got hi")),
    1: ('ros.call("/double", "std_srvs/SetBool", data=True, timeout=20)',
        lambda r: (r.success, r.message) == (False, "got True")),
}


def test_a_service_call_from_a_block_round_trips(peer, interpreter):
    peer("service", "/double")
    call, check = SERVICE[VERSION]
    run = interpreter(f"(var answer := [None])\n(machine m (state s (onentry [answer = {call}])))"
                      "\n(spawn m s)\n")
    assert run.notifications == [], notifications(run)
    assert check(run.variables()["answer"])


def test_a_service_nobody_offers_is_a_clear_timeout_notification(interpreter):
    kind = "test_msgs/srv/BasicTypes" if VERSION == 2 else "std_srvs/SetBool"
    run = interpreter(f'(var answer := [ros.call("/nobody", "{kind}", timeout=0.2)])\n')
    assert len(run.notifications) == 1, notifications(run)
    [problem] = run.notifications
    assert "service /nobody is not available (waited 0.2 s)" in problem.message
    assert problem.line == 1


@pytest.mark.parametrize(("init", "expected"), [
    ('ros.publisher("/x", "geometry_msgs/Twits")',
     "unknown message type 'geometry_msgs/Twits' (did you mean 'Twist'?)"),
    ('ros.publisher("/x", "geometry_msgs/Twist").publish(liner={"x": 1})',
     "geometry_msgs/Twist has no field 'liner' (did you mean 'linear'?) "
     "(fields: linear: geometry_msgs/Vector3, angular: geometry_msgs/Vector3)"),
    ('ros.publisher("/x", "geometry_msgs/Twist").publish(linear={"x": "fast"})',
     "geometry_msgs/Twist.linear (geometry_msgs/Vector3).x: expected a number"),
])
def test_bad_types_and_fields_are_notifications_naming_the_type(interpreter, init, expected):
    run = interpreter(f"(var p := [{init}])\n(machine m (state s))\n(spawn m s)\n")
    # Exactly one error, and it names the bad type or field; every notification is listed
    # if this fails. (Twice on a clean CI run a second notification came with it, its kind
    # not recorded; the `interpreter` fixture now has no slow-block budget, so it cannot be
    # a slow-block warning any more.)
    errors = [n for n in run.notifications if n.severity == "error"]
    assert len(errors) == 1 and expected in errors[0].message, notifications(run)
    run.step()  # the interpreter goes on
    assert run.active_states() == ["m/s"]


@pytest.mark.ros2
@pytest.mark.skipif(VERSION != 2, reason="actions are ROS 2")
def test_an_action_goal_round_trips_against_a_fibonacci_server(peer, interpreter):
    peer("fibonacci", "/fib")
    run = interpreter("""
(var goal := [ros.action("/fib", "test_msgs/action/Fibonacci")])
(machine m
  (state asking (onentry [goal.send(order=6, timeout=20)]))
  (state done)
  (event finished [goal.done])
  (on finished asking -> done t-done))
(spawn m asking)
""")
    step_until(run, lambda: run.active_states() == ["m/done"], "the goal to finish")
    goal = run.variables()["goal"]
    assert run.notifications == [], notifications(run)
    assert goal.status == "succeeded"
    assert list(goal.result.sequence) == [0, 1, 1, 2, 3, 5, 8]
    assert goal.feedback is not None and list(goal.feedback.sequence)[:3] == [0, 1, 1]


@pytest.mark.ros1
@pytest.mark.skipif(VERSION != 1, reason="actionlib is ROS 1")
def test_an_actionlib_goal_round_trips_against_a_simple_action_server(peer, interpreter):
    peer("count", "/count")
    run = interpreter("""
(var goal := [ros.action("/count", "actionlib/TestAction")])
(machine m
  (state asking (onentry [goal.send(goal=4, timeout=20)]))
  (state done)
  (event finished [goal.done])
  (on finished asking -> done t-done))
(spawn m asking)
""")
    step_until(run, lambda: run.active_states() == ["m/done"], "the goal to finish")
    goal = run.variables()["goal"]
    assert run.notifications == [], notifications(run)
    assert goal.status == "succeeded"
    assert goal.result.result == 40  # the Goal field called goal was set (4 * 10)
    assert goal.feedback is not None and 1 <= goal.feedback.feedback <= 4
    run.update(run.program.source.replace("goal.send(goal=4, timeout=20)",
                                          "goal.send({'goal': 2}, timeout=20)"))
    run.restart()
    step_until(run, lambda: run.variables()["goal"].done, "the second goal (a dict)")
    assert run.variables()["goal"].result.result == 20


PARAM = """
(var cmd := [ros.publisher("/param_cmd", "geometry_msgs/Twist")])
(var speed := [ros.param("%s", 0.0)])
(machine m (state go (running [cmd.publish(linear={"x": speed})])))
(spawn m go)
"""


def test_parameters_pass_through_the_ros_arguments(peer, spawn, write):
    echo = peer("echo", "/param_cmd")
    name, passed = {2: ("speed", ["--ros-args", "-p", "speed:=0.3"]),
                    1: ("~speed", ["_speed:=0.3"])}[VERSION]
    # --ros-args takes every word after it, so it comes last
    run = spawn(*lrp_args("run", write(PARAM % name), ros_flag(), "--duration", "60", "-q",
                          *passed))
    assert echo.json_line()["linear"] == [0.3, 0.0, 0.0], run.finish()
    run.finish()
