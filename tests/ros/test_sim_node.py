"""``lrp sim-node`` driven by ``lrp run`` over ROS, across processes: the paper's line
follower to the first obstacle, and two robots with two interpreters in two namespaces."""

from __future__ import annotations

import json
import re
import time

import pytest

from .conftest import ROOT, lrp_args, ros_flag, wait_until

pytestmark = [pytest.mark.ros2, pytest.mark.ros1]

LINE_FOLLOWER = ROOT / "examples" / "ros" / "line_follower.lrp"


def test_the_line_follower_drives_the_sim_node_to_the_first_obstacle_and_turns(
        spawn, tmp_path):
    # --lockstep: a closed loop across two processes; without it a busy machine lets the
    # world run ahead of the controller, which then loses the line (seen under load)
    sim = spawn(*lrp_args("sim-node", "--world", "line", ros_flag(), "--speed", "5",
                          "--lockstep"))
    trace = tmp_path / "trace.jsonl"
    run = spawn(*lrp_args("run", str(LINE_FOLLOWER), ros_flag(), "--use-sim-time",
                          "--until", "follower/bumpturn", "--duration", "300",
                          "--trace", str(trace), "-q"))
    try:
        status = run.wait(timeout=600)
    except AssertionError as error:
        raise AssertionError(f"{error}; the sim-node said: {sim.finish()}") from None
    assert status == 0, run.stderr
    assert "follower/bumpturn became active" in run.stderr
    names = [r["name"] for r in map(json.loads, trace.read_text().splitlines())
             if r["kind"] == "transition"]
    assert names[-1] == "t-bumpturn"
    assert "t-looking" in names and "t-moving" in names  # it followed the line there
    bump = next(r for r in map(json.loads, trace.read_text().splitlines())
                if r.get("name") == "t-bumpturn")
    assert bump["time"] > 30_000  # simulated ms: it drove the line, did not bump at once
    sim.finish()
    distance = float(re.search(r"robot: .* distance ([\d.]+) mm", sim.stderr).group(1))
    assert distance > 1500  # along the line to a box at one of its ends


DRIVE = """
(var cmd := [ros.publisher("cmd_vel", "geometry_msgs/Twist")])
(machine m (state go (running [cmd.publish(linear={"x": %s}, angular={"z": %s})])))
(spawn m go)
"""


def test_two_interpreters_in_two_namespaces_drive_two_robots_each_its_own_way(spawn, write):
    sim = spawn(*lrp_args("sim-node", "--world", "line", ros_flag(), "--robots", "2",
                          "--speed", "2"))
    straight = spawn(*lrp_args("run", write(DRIVE % (0.1, 0.0)), ros_flag(), "--namespace",
                               "/robot0", "--node-name", "lrp0", "--use-sim-time",
                               "--duration", "4", "-q"))
    turning = spawn(*lrp_args("run", write(DRIVE % (0.0, 1.0)), ros_flag(), "--namespace",
                              "/robot1", "--node-name", "lrp1", "--use-sim-time",
                              "--duration", "4", "-q"))
    try:
        assert straight.wait() == 0, straight.stderr
        assert turning.wait() == 0, turning.stderr
    except AssertionError as error:
        raise AssertionError(f"{error}; the sim-node said: {sim.finish()}") from None
    sim.finish()
    poses = dict(re.findall(r"(robot\d): (x=.*)", sim.stderr))
    numbers = {name: [float(v) for v in re.findall(r"-?[\d.]+(?= )", text)]
               for name, text in poses.items()}
    x0, y0, heading0, distance0 = numbers["robot0"]
    x1, y1, heading1, distance1 = numbers["robot1"]
    assert x0 > 700 and abs(y0 - 346) < 5 and (heading0 < 2 or heading0 > 358)
    assert distance0 > 200
    assert abs(x1 - 360) < 5 and abs(y1 - 346) < 5 and distance1 < 5  # turned on the spot
    assert 20 < heading1 < 340


def test_the_sim_node_stops_a_robot_that_gets_no_command_for_half_a_second(spawn, ros):
    spawn(*lrp_args("sim-node", "--world", "line", ros_flag()))
    cmd = ros.publisher("/cmd_vel", "geometry_msgs/Twist")
    odom = ros.subscriber("/odom", "nav_msgs/Odometry")
    light = ros.subscriber("/light", "std_msgs/Int32")

    def moved() -> bool:
        cmd.publish(linear={"x": 0.1})
        time.sleep(0.02)
        return odom.value is not None and odom.value.pose.pose.position.x > 0.52

    wait_until(moved, what="the robot to drive on cmd_vel")
    assert light.count > 0 and odom.value.header.frame_id == "odom"
    wait_until(lambda: odom.value.twist.twist.linear.x == 0.0, what="the command timeout")
    stopped, count = odom.value.pose.pose.position.x, odom.count
    wait_until(lambda: odom.count >= count + 10, what="ten more odometry messages")
    assert odom.value.pose.pose.position.x == stopped
