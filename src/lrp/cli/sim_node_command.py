"""``lrp sim-node``: the built-in simulator as a ROS 2 or ROS 1 node (see `lrp.ros.simnode`).

It composes the simulator (through `lrp.cli.simulated`) with a ROS transport; Ctrl-C or
SIGTERM stops it, and a summary of each robot's pose and distance ends the run on stderr.
"""

from __future__ import annotations

import signal
import threading
from typing import Any

import click

from ..runtime.backend import BackendError
from .option_types import parse_speed
from .ros_args import RosArgsCommand, passed_through
from .source import fail

MAX_ROBOTS = 16


@click.command(name="sim-node", cls=RosArgsCommand)
@click.option("--world", "world", default="line", show_default=True, metavar="NAME|PATH.toml",
              help="A built-in world, or a world file.")
@click.option("--ros2", is_flag=True, help="Run as a ROS 2 node.")
@click.option("--ros1", is_flag=True, help="Run as a ROS 1 node.")
@click.option("--speed", metavar="X", callback=parse_speed,
              help="Simulated time per wall time [1]; the node publishes /clock.")
@click.option("--robots", type=click.IntRange(1, MAX_ROBOTS), default=1, show_default=True,
              help="Robots in the world; with 2 or more their topics are under robotK/.")
@click.option("--node-name", default="lrp_sim", show_default=True, metavar="NAME")
@click.option("--namespace", default="", metavar="NS", help="The node's namespace.")
@click.option("--duration", type=click.FloatRange(min=0, min_open=True), metavar="S",
              help="Stop after S seconds of simulated time.")
@click.option("--lockstep", is_flag=True,
              help="Wait for the controllers: never run more than 50 ms of simulated time "
                   "past a robot's latest cmd_vel (waiting up to 0.25 s a step).")
@click.option("-q", "--quiet", is_flag=True, help="No summary at the end.")
def sim_node(world: str, ros2: bool, ros1: bool, speed: float | None, robots: int,
             node_name: str, namespace: str, duration: float | None, lockstep: bool,
             quiet: bool) -> None:
    """Run the simulator as a ROS node: cmd_vel in; light, bumper, range, odom, /clock out.

    Topics and rates are in docs/ros.md. A robot with no command for 0.5 s stops.
    """
    if ros1 == ros2:
        raise click.UsageError("give one of --ros2 and --ros1")
    ros_args, remaps = passed_through()
    if ros1 and ros_args:
        raise click.UsageError("--ros-args is for ROS 2; ROS 1 takes remappings name:=value")
    from . import simulated

    version = 2 if ros2 else 1
    try:
        chosen = simulated.choose_world(None if world.endswith(".toml") else world,
                                        world if world.endswith(".toml") else None)
        fleet = simulated.make_fleet(chosen, robots)
        transport = _transport(version, node_name, namespace, ros_args if ros2 else remaps)
    except BackendError as error:
        fail(str(error), 2)
    from ..ros.simnode import SimNode

    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node: SimNode | None = None
    try:
        node = SimNode(transport, fleet, version, speed=1.0 if speed is None else speed,
                       lockstep=lockstep)
        node.run(None if duration is None else duration * 1000.0, stop)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        transport.close()
    if node is not None and not quiet:
        for line in node.summary():
            click.echo(line, err=True)


def _transport(version: int, node_name: str, namespace: str, passed: tuple[str, ...]) -> Any:
    if version == 2:
        from ..ros.ros2 import Ros2Node

        node: Any = Ros2Node(node_name, namespace, passed)
    else:
        from ..ros.ros1 import Ros1Node

        node = Ros1Node(node_name, namespace, passed)
    node.setup()
    return node
