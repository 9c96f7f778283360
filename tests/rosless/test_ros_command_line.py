"""``--ros2`` / ``--ros1`` and ``lrp sim-node`` where ROS is not installed (the main venv):
one line naming what to install, exit status 2; option conflicts; pass-through arguments."""

from __future__ import annotations

import os
import subprocess
import sys

import click
import pytest

from lrp.cli.ros_args import RosArgsCommand, sim_time_in

CI_ENV = {**os.environ, "CI": "true", "PYTHONUNBUFFERED": "1"}
BLINK = "(machine blink (state on) (state off) (ontime 30 on -> off t-off)" \
        " (ontime 30 off -> on t-on))\n(spawn blink on)\n"


def lrp(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "lrp", *args], capture_output=True, text=True,
                          env=CI_ENV, timeout=60, stdin=subprocess.DEVNULL)


@pytest.fixture
def program(tmp_path):
    path = tmp_path / "blink.lrp"
    path.write_text(BLINK)
    return str(path)


def test_the_main_environment_has_no_ros():
    code = "import importlib.util as u; print(u.find_spec('rclpy'), u.find_spec('rospy'))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    assert out.strip() == "None None"


@pytest.mark.parametrize(("flag", "command"), [
    ("--ros2", "pip install 'ros-jazzy-rclpy[fastrtps]' ros-jazzy-std-msgs"),
    ("--ros1", "apt-get install -y --no-install-recommends python3-rospy python3-rosmaster"),
])
def test_without_ros_a_run_says_what_to_install_in_one_line(program, flag, command):
    done = lrp("run", program, flag, "--ticks", "3")
    assert done.returncode == 2
    [line] = done.stderr.splitlines()
    assert line.startswith(f"error: ROS {flag[-1]} (")
    assert command in line
    assert "Traceback" not in done.stderr


def test_without_ros_the_sim_node_says_what_to_install(program):
    done = lrp("sim-node", "--ros2", "--speed", "2")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "pip install" in done.stderr


@pytest.mark.parametrize(("args", "message"), [
    (["--ros2", "--ros1"], "--ros2 and --ros1 exclude each other"),
    (["--ros2", "--sim", "line"], "--ros2 and --sim/--world exclude each other"),
    (["--node-name", "x"], "--node-name need(s) ROS: add --ros2 or --ros1"),
    (["--ros1", "--ros-args", "-r", "a:=b"], "--ros-args is for ROS 2"),
    (["--ros2", "cmd_vel:=/x"], "'cmd_vel:=/x': with --ros2, pass remappings after --ros-args"),
    (["--ros2", "--clock", "manual"], "--clock does not apply with --ros2"),
])
def test_ros_options_that_conflict_are_usage_errors(program, args, message):
    done = lrp("run", program, *args)
    assert done.returncode == 2
    assert message in done.stderr


def test_sim_node_needs_exactly_one_ros_version():
    done = lrp("sim-node")
    assert done.returncode == 2 and "give one of --ros2 and --ros1" in done.stderr


def test_ros_arguments_and_remappings_are_taken_out_before_parsing():
    seen = {}

    @click.command(cls=RosArgsCommand)
    @click.argument("file")
    @click.option("--ros2", is_flag=True)
    def command(file: str, ros2: bool) -> None:
        ctx = click.get_current_context()
        seen.update(file=file, ros2=ros2, meta=dict(ctx.meta))

    command.main(["f.lrp", "a:=b", "--ros2", "--ros-args", "-r", "x:=y", "-p",
                  "use_sim_time:=true", "--", "c:=d"], standalone_mode=False)
    assert seen["file"] == "f.lrp" and seen["ros2"]
    assert seen["meta"]["lrp.ros_args"] == ("-r", "x:=y", "-p", "use_sim_time:=true")
    assert seen["meta"]["lrp.remaps"] == ("a:=b", "c:=d")
    assert sim_time_in(seen["meta"]["lrp.ros_args"])
    assert not sim_time_in(("-r", "use_sim_time:=true"))


def test_importing_lrp_and_lrp_ros_loads_no_ros():
    code = ("import sys, lrp, lrp.ros, lrp.ros.api, lrp.ros.backend, lrp.cli; "
            "print([m for m in ('rclpy', 'rospy') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
