"""``lrp sim-node``: the built-in simulator as a ROS node, one robot or several.

Per robot (topics relative to the node's namespace; with ``--robots N`` under ``robotK/``):
``cmd_vel`` (geometry_msgs/Twist) in; ``light`` (std_msgs/Int32), ``bumper`` (std_msgs/Bool)
and ``range`` (sensor_msgs/Range) out every physics step (100 Hz of simulated time),
``odom`` (nav_msgs/Odometry) at 20 Hz. ``/clock`` (rosgraph_msgs/Clock) every step. A robot
that gets no command for 0.5 s of simulated time stops. ROS callbacks only store the latest
command; the simulation runs on the calling thread. With `lockstep` the world waits for the
controllers instead of running ahead of them on a busy machine.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

from ..runtime.devices import Wheel
from .messages import build

STEP_MS = 10.0
ODOM_EVERY = 5  # physics steps: 20 Hz
COMMAND_TIMEOUT_MS = 500.0
#: lockstep: the most simulated time the world runs past a robot's latest command, and the
#: longest (wall s) it waits for one before it takes a step anyway.
LOCKSTEP_LEAD_MS = 50.0
LOCKSTEP_WAIT_S = 0.25


def stamp(version: int, seconds: float) -> Any:
    """A time value for message fields: builtin_interfaces/Time (ROS 2) or seconds (ROS 1)."""
    if version == 1:
        return seconds
    whole = math.floor(seconds)
    return {"sec": int(whole), "nanosec": int(round((seconds - whole) * 1e9)) % 1_000_000_000}


class _Robot:
    """The topics of one simulated robot, and its latest command."""

    def __init__(self, node: Any, prefix: str, classes: dict[str, type],
                 arrived: threading.Event) -> None:
        self.prefix = prefix
        self.arrived = arrived
        self._lock = threading.Lock()
        self.command = (0.0, 0.0, -math.inf)  # linear m/s, angular rad/s, arrival ms
        self.publishers = {name: node.create_publisher(prefix + name, classes[name], {})
                           for name in ("light", "bumper", "range", "odom")}
        self.subscription = node.create_subscription(prefix + "cmd_vel", classes["cmd_vel"], {},
                                                     self._arrived)
        self.now_ms: Callable[[], float] = lambda: 0.0

    def _arrived(self, twist: Any) -> None:  # on a ROS thread
        with self._lock:
            self.command = (float(twist.linear.x), float(twist.angular.z), self.now_ms())
        self.arrived.set()


class SimNode:
    """Runs `fleet` (an `lrp.sim.fleet.Fleet`) on `transport` (a ROS 2 or ROS 1 node)."""

    def __init__(self, transport: Any, fleet: Any, version: int, *, speed: float = 1.0,
                 lockstep: bool = False, say: Callable[[str], None] = print) -> None:
        from .messages import resolve

        self.transport = transport
        self.fleet = fleet
        self.version = version
        self.speed = speed
        self.lockstep = lockstep
        self.say = say
        self._arrived = threading.Event()  # a command came (for lockstep's wait)
        classes = {"cmd_vel": resolve("geometry_msgs/Twist"), "light": resolve("std_msgs/Int32"),
                   "bumper": resolve("std_msgs/Bool"), "range": resolve("sensor_msgs/Range"),
                   "odom": resolve("nav_msgs/Odometry")}
        self.classes = classes
        self._clock_class = resolve("rosgraph_msgs/Clock")
        self._clock = transport.create_publisher("/clock", self._clock_class, {})
        count = len(fleet.robots)
        self.robots = [_Robot(transport, f"robot{k}/" if count > 1 else "", classes,
                              self._arrived) for k in range(count)]
        for robot in self.robots:
            robot.now_ms = lambda: float(self.fleet.time_ms)
        self.steps = 0

    def run(self, duration_ms: float | None = None,
            stop: threading.Event | None = None) -> None:
        """Step the world in real time times `speed` until `duration_ms` or `stop`."""
        stop = stop or threading.Event()
        wall_origin = time.perf_counter()
        sim_origin = self.fleet.time_ms
        while not stop.is_set():
            if duration_ms is not None and self.fleet.time_ms >= duration_ms:
                return
            if self.lockstep:
                self._wait_for_controllers(stop)
            self.step()
            if math.isinf(self.speed):
                continue
            target = wall_origin + (self.fleet.time_ms - sim_origin) / self.speed / 1000.0
            ahead = target - time.perf_counter()
            if ahead > 0:
                stop.wait(ahead)
            elif ahead < -1.0:  # fell behind by more than a second: do not rush
                wall_origin, sim_origin = time.perf_counter(), self.fleet.time_ms

    def _behind(self) -> bool:
        """Whether a robot's controller is behind: its latest command is more than
        `LOCKSTEP_LEAD_MS` old, but not so old that the robot has stopped (a robot that
        never got a command, or whose controller went away, holds nothing back)."""
        now = self.fleet.time_ms
        return any(LOCKSTEP_LEAD_MS < now - robot.command[2] <= COMMAND_TIMEOUT_MS
                   for robot in self.robots)

    def _wait_for_controllers(self, stop: threading.Event) -> None:
        """Lockstep: before the next step, wait (up to `LOCKSTEP_WAIT_S` of wall time) until
        every controller that is behind has sent a command; a step that publishes nothing
        (one that only changes state) cannot hold the world back for longer."""
        deadline = time.perf_counter() + LOCKSTEP_WAIT_S
        while not stop.is_set():
            self._arrived.clear()
            left = deadline - time.perf_counter()
            if not self._behind() or left <= 0:
                return
            self._arrived.wait(min(left, 0.05))  # and look at `stop` now and then

    def step(self) -> None:
        """Apply the commands, advance one physics step, publish the readings."""
        now = self.fleet.time_ms
        for robot, simulation in zip(self.robots, self.fleet.robots, strict=True):
            linear, angular, arrived = robot.command
            if now - arrived > COMMAND_TIMEOUT_MS:
                linear = angular = 0.0
            self._drive(simulation, linear, angular)
        self.fleet.advance(STEP_MS)
        self.steps += 1
        seconds = self.fleet.time_ms / 1000.0
        self.transport.publish(self._clock, build(self._clock_class,
                                                  {"clock": stamp(self.version, seconds)}))
        for index, robot in enumerate(self.robots):
            self._publish(index, robot, seconds)

    def _drive(self, simulation: Any, linear: float, angular: float) -> None:
        spec = simulation.spec
        forward = linear * 1000.0
        left = forward - angular * spec.wheel_base / 2
        right = forward + angular * spec.wheel_base / 2
        fastest = max(abs(left), abs(right))
        if fastest > spec.max_wheel_speed:
            left, right = (left * spec.max_wheel_speed / fastest,
                           right * spec.max_wheel_speed / fastest)
        simulation.stop_wheel()
        simulation.queue_travel(Wheel.LEFT, left * STEP_MS / 1000.0)
        simulation.queue_travel(Wheel.RIGHT, right * STEP_MS / 1000.0)

    def _publish(self, index: int, robot: _Robot, seconds: float) -> None:
        simulation = self.fleet.robots[index]
        publish, classes, out = self.transport.publish, self.classes, robot.publishers
        header = {"stamp": stamp(self.version, seconds),
                  "frame_id": f"{robot.prefix}range_link"}
        publish(out["light"], build(classes["light"], {"data": simulation.read_light()}))
        publish(out["bumper"], build(classes["bumper"], {"data": self.fleet.bumper(index)}))
        spec = simulation.spec
        publish(out["range"], build(classes["range"], {
            "header": header, "radiation_type": 1, "field_of_view": 0.05, "min_range": 0.0,
            "max_range": spec.range_max / 1000.0, "range": self.fleet.range(index) / 1000.0}))
        if self.steps % ODOM_EVERY:
            return
        x, y, theta = simulation.pose
        linear, angular, arrived = robot.command
        if self.fleet.time_ms - arrived > COMMAND_TIMEOUT_MS:
            linear = angular = 0.0
        publish(out["odom"], build(classes["odom"], {
            "header": {"stamp": stamp(self.version, seconds), "frame_id": "odom"},
            "child_frame_id": f"{robot.prefix}base_link",
            "pose": {"pose": {"position": {"x": x / 1000.0, "y": y / 1000.0},
                              "orientation": {"z": math.sin(theta / 2),
                                              "w": math.cos(theta / 2)}}},
            "twist": {"twist": {"linear": {"x": linear}, "angular": {"z": angular}}}}))

    def summary(self) -> list[str]:
        lines = [f"simulated time {self.fleet.time_ms / 1000.0:.3f} s, {self.steps} steps"]
        for robot, simulation in zip(self.robots, self.fleet.robots, strict=True):
            x, y, theta = simulation.pose
            samples = simulation.trajectory()
            distance = sum(math.hypot(b.x - a.x, b.y - a.y)
                           for a, b in zip(samples, samples[1:], strict=False))
            name = robot.prefix.rstrip("/") or "robot"
            lines.append(f"{name}: x={x:.1f} mm, y={y:.1f} mm, heading="
                         f"{math.degrees(theta) % 360:.1f} deg, distance {distance:.1f} mm")
        return lines
