"""Replaying a ROS run needs no ROS: recorded messages, subscribers and publishers."""

from __future__ import annotations

import math

import pytest

from lrp.recording.reader import Recording
from lrp.recording.replay import divergence, record_steps
from lrp.recording.ros_replay import RecordedMessage, ReplayRos


def test_a_recorded_message_reads_like_the_ros_message():
    message = RecordedMessage({"linear": {"x": 0.2, "y": 0.0}, "points": [{"z": 1}]})
    assert message.linear.x == 0.2 and message.points[0].z == 1
    assert message == RecordedMessage({"linear": {"x": 0.2, "y": 0.0}, "points": [{"z": 1}]})
    with pytest.raises(AttributeError, match="no field 'liner'"):
        _ = message.liner


def replayed(samples, now=0.0, horizon=0.0):
    clock = {"now": now, "horizon": horizon}
    recording = Recording(ros={"version": 2, "node": "/lrp", "origin": 100.0},
                          topics={"/light": samples}, params={"~speed": 0.3})
    commands: list[dict] = []
    ros = ReplayRos(recording, lambda: clock["now"], commands.append, lambda: clock["horizon"])
    return ros, clock, commands


def test_a_subscriber_hands_out_values_as_of_the_time_and_in_read_order_within_a_step():
    samples = [(5.0, 1, ({"data": 1}, 4.0, 1)), (12.0, 5, ({"data": 2}, 11.0, 2)),
               (15.0, 6, ({"data": 3}, 14.0, 3))]
    ros, clock, _ = replayed(samples)
    light = ros.subscriber("/light", "std_msgs/Int32")
    # reads 1-3, before the first step: nothing recorded yet
    assert light.value is None and light.count == 0 and math.isinf(light.age)
    clock.update(now=10.0, horizon=20.0)  # a step recorded from 10 to 20 ms
    assert light.value.data == 1  # read 4: the value recorded before the step
    assert light.value.data == 2  # read 5: the value that arrived during it, at that read
    assert light.count == 3 and light.age == pytest.approx(0.0)
    clock.update(now=30.0, horizon=40.0)
    assert light.value.data == 3 and light.age == pytest.approx(0.016)


def test_publishing_goes_nowhere_and_params_and_time_are_the_recorded_ones():
    ros, clock, commands = replayed([], now=1500.0)
    cmd = ros.publisher("/cmd_vel", "geometry_msgs/Twist")
    cmd.publish({"linear": {"x": 0.1}}, angular={"z": 1.0})
    assert commands == [{"topic": "/cmd_vel", "type": "geometry_msgs/Twist",
                         "message": {"linear": {"x": 0.1}, "angular": {"z": 1.0}}}]
    assert ros.param("~speed", 0.0) == 0.3 and ros.param("other", 7) == 7
    assert ros.now() == pytest.approx(101.5)
    with pytest.raises(RuntimeError, match="service responses are not recorded"):
        ros.call("/double", "test_msgs/srv/BasicTypes")


def test_a_transition_in_the_same_step_is_the_same_even_at_another_time():
    recorded = [{"kind": "transition", "instance": "m", "name": "t", "time": 27.0}]
    replayed_ = [{"kind": "transition", "instance": "m", "name": "t", "time": 20.0}]
    steps = [(1, 0.0, 10.0), (2, 10.0, 19.0), (3, 20.0, 30.0)]
    assert record_steps(recorded, steps) == [3]
    assert divergence(recorded, replayed_, [3], [3]) == []
    assert divergence(recorded, replayed_, [3], [2]) == [
        "first divergence, transition 1: t at 0.02 s instead of 0.03 s [instance m]"]
