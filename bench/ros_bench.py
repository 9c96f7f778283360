"""Round trip sensor topic -> LRP event -> motor topic over real ROS, beside a bare echo node.

A driver node publishes std_msgs/Int32 (a sequence number) on /bench/sensor at 100 Hz and
times each geometry_msgs/Twist that comes back on /bench/motor carrying that number. The
responders, in separate processes, one after the other:

(a) ``bare echo``: a plain rclpy/rospy node whose subscription callback publishes at once;
(b) ``lrp run --rosN``: an LRP program stepped every 10 ms (a 100 Hz loop) whose event fires
    on a new sensor value and whose transition's onentry publishes the motor command.

Prints median, p95 and max (ms) and how many of the sent values came back: a loop that
samples at 100 Hz answers only the latest of the values that arrived between two steps, so
the LRP row answers fewer than all (its summary's step rate is printed too). Run inside the
network namespace for ROS 2 (``make bench-ros``), or ``python bench/ros_bench.py --ros1``
with a ROS 1 venv (it starts a rosmaster on a free port when none answers).
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent

PROGRAM = """
(var sensor := [ros.subscriber("/bench/sensor", "std_msgs/Int32")])
(var motor := [ros.publisher("/bench/motor", "geometry_msgs/Twist")])
(var last := [-1])
(machine m
  (state waiting (onentry [
    if sensor.value is not None and sensor.value.data != last:
        last = sensor.value.data
        motor.publish(linear={"x": float(last)})]))
  (event fresh [sensor.value is not None and sensor.value.data != last])
  (on fresh waiting -> waiting t-react))
(spawn m waiting)
"""

ECHO = """
import sys, signal, threading
version = sys.argv[1]
stop = threading.Event()
signal.signal(signal.SIGTERM, lambda *_: stop.set())
from std_msgs.msg import Int32
from geometry_msgs.msg import Twist
if version == "2":
    import rclpy
    from rclpy.executors import ExternalShutdownException
    rclpy.init(); node = rclpy.create_node("bare_echo")
    out = node.create_publisher(Twist, "/bench/motor", 10)
    def echo(m):
        t = Twist(); t.linear.x = float(m.data); out.publish(t)
    node.create_subscription(Int32, "/bench/sensor", echo, 10)
    def spin():
        try:
            rclpy.spin(node)
        except ExternalShutdownException:
            pass
    thread = threading.Thread(target=spin); thread.start()
    stop.wait(); rclpy.shutdown(); thread.join(); node.destroy_node()
else:
    import rospy
    rospy.init_node("bare_echo", disable_signals=True)
    out = rospy.Publisher("/bench/motor", Twist, queue_size=10)
    def echo(m):
        t = Twist(); t.linear.x = float(m.data); out.publish(t)
    rospy.Subscriber("/bench/sensor", Int32, echo)
    stop.wait(); rospy.signal_shutdown("done")
"""


class Driver:
    """The measuring node: sends numbered sensor values, times the motor commands."""

    def __init__(self, version: int) -> None:
        self.version = version
        self.sent: dict[int, float] = {}
        self.rtt: dict[int, float] = {}
        self.lock = threading.Lock()
        from geometry_msgs.msg import Twist
        from std_msgs.msg import Int32

        self.Int32 = Int32
        if version == 2:
            import rclpy
            from rclpy.executors import SingleThreadedExecutor

            self.rclpy = rclpy
            rclpy.init()
            self.node = rclpy.create_node("bench_driver")
            self.out = self.node.create_publisher(Int32, "/bench/sensor", 10)
            self.node.create_subscription(Twist, "/bench/motor", self.back, 10)
            self.executor = SingleThreadedExecutor()
            self.executor.add_node(self.node)
            self.thread = threading.Thread(target=self._spin, daemon=True)
            self.thread.start()
        else:
            import rospy

            rospy.init_node("bench_driver", disable_signals=True)
            self.out = rospy.Publisher("/bench/sensor", Int32, queue_size=10)
            rospy.Subscriber("/bench/motor", Twist, self.back)

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            self.executor.spin()
        except ExternalShutdownException:
            pass

    def back(self, message: Any) -> None:
        now = time.perf_counter()
        number = int(message.linear.x)
        with self.lock:
            if number in self.sent and number not in self.rtt:
                self.rtt[number] = (now - self.sent[number]) * 1000.0

    def measure(self, samples: int, first: int) -> tuple[list[float], int]:
        """Send until one comes back (matching), then `samples` values at 100 Hz."""
        number = first
        deadline = time.monotonic() + 60
        while True:  # warm-up: until the responder answers
            self._send(number)
            number += 1
            time.sleep(0.01)
            with self.lock:
                if self.rtt:
                    break
            if time.monotonic() > deadline:
                raise SystemExit("no answer from the responder in 60 s")
        with self.lock:
            self.rtt.clear()
        start = number
        tick = time.perf_counter()
        for _ in range(samples):
            self._send(number)
            number += 1
            tick += 0.01
            time.sleep(max(0.0, tick - time.perf_counter()))
        time.sleep(0.5)
        with self.lock:
            values = [v for k, v in self.rtt.items() if k >= start]
        return values, number

    def _send(self, number: int) -> None:
        with self.lock:
            self.sent[number] = time.perf_counter()
        self.out.publish(self.Int32(data=number))

    def close(self) -> None:
        if self.version == 2:
            self.rclpy.shutdown()
            self.thread.join()
            self.node.destroy_node()
        else:
            import rospy

            rospy.signal_shutdown("bench done")


def ensure_master() -> subprocess.Popen[bytes] | None:
    """A rosmaster on a free port, unless ROS_MASTER_URI answers already."""
    import xmlrpc.client

    uri = os.environ.get("ROS_MASTER_URI", "")
    if uri:
        try:
            with xmlrpc.client.ServerProxy(uri) as master:
                master.getPid("/bench")
            return None
        except OSError:
            pass
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
                      ROS_HOME=tempfile.mkdtemp(prefix="lrp-bench-roshome-"))
    proc = subprocess.Popen(["/usr/bin/rosmaster", "--core", "-p", str(port)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    for _ in range(200):
        try:
            with xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]) as master:
                master.getPid("/bench")
            return proc
        except OSError:
            time.sleep(0.05)
    raise SystemExit("rosmaster did not start")


def summary(name: str, values: list[float], sent: int) -> str:
    if not values:
        return f"{name:<28} nothing came back"
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]
    return (f"{name:<28} median {statistics.median(ordered):7.2f}  p95 {p95:7.2f}  "
            f"max {ordered[-1]:7.2f}  back {len(values):4d}/{sent}")


def step_rate(stderr: str) -> str:
    """``lrp run``'s steps per second, from its summary (empty for other responders)."""
    import re

    steps = re.search(r"\n  steps +(\d+)", stderr)
    seconds = re.search(r"\n  interpreter time +([\d.]+) s", stderr)
    if steps is None or seconds is None or float(seconds.group(1)) == 0:
        return ""
    return f"  ({int(steps.group(1)) / float(seconds.group(1)):.0f} steps/s)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--ros2", action="store_true")
    group.add_argument("--ros1", action="store_true")
    parser.add_argument("--samples", type=int, default=500)
    args = parser.parse_args()
    version = 2 if args.ros2 else 1
    master = ensure_master() if version == 1 else None
    driver = Driver(version)
    program = Path(tempfile.mkdtemp(prefix="lrp-bench-")) / "react.lrp"
    program.write_text(PROGRAM)
    responders = [
        ("bare echo (rclpy)" if version == 2 else "bare echo (rospy)",
         [sys.executable, "-c", ECHO, str(version)]),
        (f"lrp run --ros{version} (100 Hz)",
         [sys.executable, "-m", "lrp", "run", str(program), f"--ros{version}", "--delay", "10",
          "-q", "--node-name", "bench_lrp"]),
    ]
    print(f"ROS {version}: sensor -> responder -> motor round trip, ms, "
          f"{args.samples} values at 100 Hz")
    number = 0
    try:
        for name, command in responders:
            proc = subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, env=os.environ.copy())
            try:
                values, number = driver.measure(args.samples, number + 1000)
            finally:
                proc.terminate()
                _, stderr = proc.communicate(timeout=30)
            print(summary(name, values, args.samples) + step_rate(stderr), flush=True)
    finally:
        driver.close()
        if master is not None:
            master.terminate()
            master.wait(10)


if __name__ == "__main__":
    main()
