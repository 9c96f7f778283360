"""Live edits under ROS: a handle dropped from a variable is closed, in the graph too."""

from __future__ import annotations

import pytest

from .conftest import publisher_count, subscriber_count, wait_until

pytestmark = [pytest.mark.ros2, pytest.mark.ros1]

PROGRAM = """
(var cmd := [ros.publisher("/edit_a", "geometry_msgs/Twist")])
(var sensor := [ros.subscriber("/edit_sensor", "std_msgs/Int32")])
(machine m (state s (running [cmd.publish(linear={"x": 1.0})])))
(spawn m s)
"""


def test_changing_a_publishers_topic_moves_the_traffic_and_removes_the_old_one(
        interpreter, backend, peer):
    old_echo = peer("echo", "/edit_a")
    run = interpreter(PROGRAM)
    wait_until(lambda: run.step() and old_echo.lines.qsize() > 0, what="traffic on /edit_a")
    new_echo = peer("echo", "/edit_b")
    result = run.update(PROGRAM.replace("/edit_a", "/edit_b"))
    assert result.applied and not result.restarted
    wait_until(lambda: run.step() and new_echo.lines.qsize() > 0, what="traffic on /edit_b")
    assert new_echo.json_line()["linear"][0] == 1.0
    wait_until(lambda: publisher_count(backend, "/edit_a") == 0,
               what="the old publisher to leave the graph")
    assert publisher_count(backend, "/edit_b") == 1


def test_removing_a_subscriber_variable_unsubscribes(interpreter, backend):
    run = interpreter(PROGRAM)
    wait_until(lambda: subscriber_count(backend, "/edit_sensor") == 1, what="the subscription")
    run.update(PROGRAM.replace('(var sensor := [ros.subscriber("/edit_sensor", '
                               '"std_msgs/Int32")])\n', ""))
    wait_until(lambda: subscriber_count(backend, "/edit_sensor") == 0,
               what="the subscription to leave the graph")
    assert [h.topic for h in backend.ros.handles] == ["/edit_a"]


def test_a_thousand_edits_leave_the_publisher_and_subscription_counts_unchanged(
        interpreter, backend, peer):
    peer("publish", "/edit_sensor", "5")  # traffic on the subscriptions being replaced
    run = interpreter(PROGRAM)
    wait_until(lambda: publisher_count(backend, "/edit_a") == 1
               and subscriber_count(backend, "/edit_sensor") == 1, what="the first handles")
    for n in range(1000):
        # a changed initialiser (a QoS depth) re-initialises both variables
        depth = {2: "depth", 1: "queue_size"}[backend.version]
        edited = PROGRAM.replace('"geometry_msgs/Twist")', f'"geometry_msgs/Twist", '
                                 f'{depth}={10 + n % 2})')
        edited = edited.replace('"std_msgs/Int32")', f'"std_msgs/Int32", {depth}={10 + n % 2})')
        assert run.update(edited).applied
        run.step()
    assert len(backend.ros.handles) == 2
    wait_until(lambda: publisher_count(backend, "/edit_a") == 1
               and subscriber_count(backend, "/edit_sensor") == 1,
               what="the counts to settle at one publisher and one subscription")
    # and the node still hears (ROS 2: its spin thread survived the destroyed entities)
    wait_until(lambda: run.variables()["sensor"].count >= 2, what="messages after the edits")


def test_a_restart_closes_the_old_handles_and_keeps_the_node(interpreter, backend):
    run = interpreter(PROGRAM)
    first = list(backend.ros.handles)
    run.restart()
    assert all(handle.closed for handle in first)
    assert len(backend.ros.handles) == 2
    wait_until(lambda: publisher_count(backend, "/edit_a") == 1, what="one publisher")


CONTAINED = """
(var outs := [{"left": ros.publisher("/box_l", "geometry_msgs/Twist"),
               "more": [ros.publisher("/box_r", "geometry_msgs/Twist")]}])
(var ins := [(ros.subscriber("/box_s", "std_msgs/Int32"),)])
(var thing := [
box = type("Box", (), {})()
box.pub = ros.publisher("/box_o", "geometry_msgs/Twist")
box])
(machine m (state s (running [outs["left"].publish(); thing.pub.publish()])))
(spawn m s)
"""
BOX_TOPICS = ("/box_l", "/box_r", "/box_o")


def box_counts(backend) -> tuple[int, ...]:
    return (*(publisher_count(backend, t) for t in BOX_TOPICS),
            subscriber_count(backend, "/box_s"))


def test_handles_inside_a_dict_list_tuple_or_object_are_closed_with_their_variable(
        interpreter, backend):
    run = interpreter(CONTAINED)
    wait_until(lambda: box_counts(backend) == (1, 1, 1, 1), what="the contained handles")
    run.step()
    edited = CONTAINED.split("(var ins")[0] + "(machine m (state s))\n(spawn m s)\n"
    assert run.update(edited).applied
    wait_until(lambda: box_counts(backend) == (1, 1, 0, 0),
               what="the tuple's subscription and the object's publisher to leave the graph")
    assert sorted(h.topic for h in backend.ros.handles) == ["/box_l", "/box_r"]
    run.update("(machine m (state s))\n(spawn m s)\n")
    wait_until(lambda: box_counts(backend) == (0, 0, 0, 0),
               what="the dict's publishers to leave the graph")
    assert backend.ros.handles == []


def test_a_handle_a_block_removes_from_a_list_is_closed_after_the_step(interpreter, backend):
    run = interpreter('(var outs := [[ros.publisher("/box_l", "geometry_msgs/Twist"), '
                      'ros.publisher("/box_r", "geometry_msgs/Twist")]])\n'
                      '(machine m (state s (running [\nif len(outs) > 1:\n    outs.pop()])))\n'
                      '(spawn m s)\n')
    second = backend.ros.handles[1]
    run.step()
    assert second.closed and [h.topic for h in backend.ros.handles] == ["/box_l"]
    wait_until(lambda: publisher_count(backend, "/box_r") == 0, what="/box_r to go")


def test_a_thousand_edits_of_contained_handles_leave_the_counts_unchanged(
        interpreter, backend):
    run = interpreter(CONTAINED)
    wait_until(lambda: box_counts(backend) == (1, 1, 1, 1), what="the contained handles")
    depth = {2: "depth", 1: "queue_size"}[backend.version]
    for n in range(1000):
        edited = CONTAINED.replace('"geometry_msgs/Twist")', f'"geometry_msgs/Twist", '
                                   f'{depth}={10 + n % 2})')
        edited = edited.replace('"std_msgs/Int32")', f'"std_msgs/Int32", {depth}={10 + n % 2})')
        assert run.update(edited).applied
        run.step()
    assert len(backend.ros.handles) == 4
    wait_until(lambda: box_counts(backend) == (1, 1, 1, 1),
               what="the counts to settle at one publisher and one subscription each")


def test_lrp_run_watch_closes_the_publisher_an_edit_of_the_file_drops(
        spawn, backend, tmp_path):
    import os

    from .conftest import lrp_args, ros_flag

    program = tmp_path / "watched.lrp"
    text = PROGRAM.replace("/edit_a", "/watch_a").replace("/edit_sensor", "/watch_sensor")
    program.write_text(text)
    spawn(*lrp_args("run", str(program), ros_flag(), "--watch", "--duration", "120", "-q"))
    wait_until(lambda: publisher_count(backend, "/watch_a") == 1, what="lrp's publisher")
    edited = tmp_path / "edited.lrp"
    edited.write_text(text.replace("/watch_a", "/watch_b"))
    os.replace(edited, program)  # saved as editors do
    wait_until(lambda: publisher_count(backend, "/watch_b") == 1, what="the new publisher")
    wait_until(lambda: publisher_count(backend, "/watch_a") == 0,
               what="the old publisher to leave the graph")
    assert subscriber_count(backend, "/watch_sensor") == 1
