"""``lrp run --use-sim-time`` when /clock does not move on: a warning, and Ctrl-C/SIGTERM
still end the run with its summary; a ROS 2 node whose spin thread dies says so and ends the
run (CI once saw a run on simulated time that did not end, and nothing said why)."""

from __future__ import annotations

import pytest

from .conftest import lrp_args, ros_flag, wait_until

DRIVE = """
(var cmd := [ros.publisher("cmd_vel", "geometry_msgs/Twist")])
(machine m (state go (running [cmd.publish(linear={"x": 0.1})])))
(spawn m go)
"""


@pytest.mark.ros2
@pytest.mark.ros1
def test_a_run_on_sim_time_warns_when_clock_stands_still_and_ends_on_sigterm(spawn, write):
    # the simulator stops after 1 s of simulated time: /clock stands still from then on (or
    # never came, if the run started after it ended: the warning says so then)
    sim = spawn(*lrp_args("sim-node", "--world", "line", ros_flag(), "--duration", "1",
                          "--speed", "2", "-q"))
    run = spawn(*lrp_args("run", write(DRIVE), ros_flag(), "--use-sim-time",
                          "--duration", "600"))
    assert sim.wait() == 0, sim.stderr
    wait_until(lambda: "/clock has not moved for" in run.stderr_so_far(),
               what=f"the warning; the run said: {run.stderr_so_far()}")
    assert run.popen.poll() is None  # it waits for the clock: --duration is simulated time
    stderr = run.finish()
    assert run.popen.returncode == 0, stderr
    assert "Ctrl-C or SIGTERM stops the run" in stderr
    assert "summary: terminated (SIGTERM)" in stderr, stderr
    assert stderr.count("/clock has not moved for") == 1, stderr  # once while it stands still


@pytest.mark.ros2
def test_a_ros2_node_whose_spin_thread_dies_says_why_and_the_run_ends_on_it(ros_env,
                                                                            capfd):
    from lrp.ros.backend import RosBackend
    from lrp.runtime.backend import BackendError

    backend = RosBackend(2, node_name="lrp_dies")
    backend.setup()
    try:
        def broken() -> None:
            raise RuntimeError("a callback nobody expected to fail")

        # an exception out of a callback ends rclpy's spin (on the spin thread)
        backend.transport.node.create_timer(0.01, broken)
        wait_until(lambda: backend.transport.failure() is not None, what="the failure")
        # failure() is set before the thread writes its traceback and returns: under load it
        # can still be alive for a moment (seen once), so give it the time to end
        backend.transport._thread.join(timeout=30)
        assert not backend.transport._thread.is_alive()
        with pytest.raises(BackendError, match="spin thread stopped on RuntimeError: a "
                                               "callback nobody expected to fail"):
            backend.after_step(10.0)
    finally:
        backend.close()
    err = capfd.readouterr().err
    assert "the node hears nothing more" in err and "Traceback" in err, err


@pytest.mark.ros2
def test_a_ros2_node_that_cannot_be_made_ends_the_run_with_its_reason(spawn, write):
    run = spawn(*lrp_args("run", write(DRIVE), ros_flag(), "--node-name", "bad name",
                          "--duration", "1"))
    assert run.wait() == 2, run.stderr
    assert "error: ROS 2 node: Invalid node name" in run.stderr
    assert "Traceback" not in run.stderr, run.stderr  # the teardown had nothing to tear down
