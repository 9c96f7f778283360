"""Round trip sensor topic -> LRP event -> motor topic over real ROS, beside a bare echo node.

A driver node publishes std_msgs/Int32 (a sequence number) on /bench/sensor at 100 Hz and
times each geometry_msgs/Twist that comes back on /bench/motor carrying that number. The
responders, in separate processes, one after the other:

(a) ``bare echo``: a plain rclpy/rospy node whose subscription callback publishes at once;
(b) ``lrp run --rosN``: an LRP program stepped every 10 ms (a 100 Hz loop) whose event fires
    on a new sensor value and whose transition's onentry publishes the motor command.

Prints median, p95 and max (ms) and how many of the sent values were answered. The LRP
program also sends back how many sensor values its subscriber had received (``.count``), so
every value it did not answer is accounted for: ``superseded`` ones reached it but a newer
one came before its next step (a step reads the latest value, as a sensor is read), ``lost``
ones never reached it. With no option, runs ROS 2 (in a private network namespace, with
.venv-ros2) and ROS 1 (with .venv-ros1, starting a rosmaster on a free port when none
answers), each in a process of its own, and prints both tables (``make bench-ros``);
``--ros2`` / ``--ros1`` measure one version in this process.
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
        motor.publish(linear={"x": float(last), "y": float(sensor.count)})]))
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
        self.delivered: dict[int, int] = {}  # number -> values the responder had by then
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
                self.delivered[number] = int(message.linear.y)

    def measure(self, samples: int, first: int) -> tuple[dict[int, tuple[float, int]], int]:
        """Send until one comes back (matching), then `samples` values at 100 Hz; each
        answered number's round trip (ms) and the responder's count of received values."""
        number = first
        deadline = time.monotonic() + 60
        with self.lock:  # answers of the previous responder must not end the warm-up
            self.rtt.clear()
            self.delivered.clear()
        while True:  # warm-up: until this responder answers
            self._send(number)
            number += 1
            time.sleep(0.01)
            with self.lock:
                if self.rtt:
                    break
            if time.monotonic() > deadline:
                raise SystemExit("no answer from the responder in 60 s")
        time.sleep(0.1)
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
            answers = {k: (v, self.delivered[k]) for k, v in self.rtt.items()
                       if start <= k < number}
        return answers, number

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


def row(name: str, answers: dict[int, tuple[float, int]], sent: int,
        steps_per_s: float | None, counted: bool) -> dict[str, Any]:
    """One responder's figures: round trips, and what became of the values not answered."""
    ordered = sorted(rtt for rtt, _ in answers.values())
    figures: dict[str, Any] = {"name": name, "sent": sent, "answered": len(ordered),
                               "steps_per_s": steps_per_s}
    if ordered:
        figures.update(
            median=statistics.median(ordered),
            p95=ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))],
            max=ordered[-1])
    numbers = sorted(answers)
    if counted and len(numbers) > 1:  # between the first and the last answer
        span = numbers[-1] - numbers[0]
        received = answers[numbers[-1]][1] - answers[numbers[0]][1]
        figures.update(superseded=received - (len(numbers) - 1), lost=span - received)
    return figures


def render(version: int, rows: list[dict[str, Any]]) -> list[str]:
    sent = rows[0]["sent"] if rows else 0
    lines = [f"ROS {version}: sensor -> responder -> motor round trip, ms, {sent} values at "
             "100 Hz",
             f"{'responder':<28} {'median':>7} {'p95':>7} {'max':>7}  {'answered':>9}  "
             f"{'superseded':>10} {'lost':>5}  loop"]
    for r in rows:
        if "median" not in r:
            lines.append(f"{r['name']:<28} nothing came back")
            continue
        superseded = str(r.get("superseded", "-"))
        lost = str(r.get("lost", "-"))
        loop = f"{r['steps_per_s']:.0f} steps/s" if r.get("steps_per_s") else ""
        lines.append(f"{r['name']:<28} {r['median']:7.2f} {r['p95']:7.2f} {r['max']:7.2f}  "
                     f"{r['answered']:>4}/{r['sent']:<4}  {superseded:>10} {lost:>5}  {loop}")
    return lines


def step_rate(stderr: str) -> float | None:
    """``lrp run``'s steps per second, from its summary (None for other responders)."""
    import re

    steps = re.search(r"\n  steps +(\d+)", stderr)
    seconds = re.search(r"\n  interpreter time +([\d.]+) s", stderr)
    if steps is None or seconds is None or float(seconds.group(1)) == 0:
        return None
    return int(steps.group(1)) / float(seconds.group(1))


def measure_version(version: int, samples: int) -> list[dict[str, Any]]:
    """Both responders, one after the other, against one driver in this process."""
    master = ensure_master() if version == 1 else None
    driver = Driver(version)
    program = Path(tempfile.mkdtemp(prefix="lrp-bench-")) / "react.lrp"
    program.write_text(PROGRAM)
    responders = [
        ("bare echo (rclpy)" if version == 2 else "bare echo (rospy)",
         [sys.executable, "-c", ECHO, str(version)], False),
        (f"lrp run --ros{version} (100 Hz)",
         [sys.executable, "-m", "lrp", "run", str(program), f"--ros{version}", "--delay", "10",
          "-q", "--node-name", "bench_lrp"], True),
    ]
    rows = []
    number = 0
    try:
        for name, command, counted in responders:
            proc = subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, env=os.environ.copy())
            try:
                answers, number = driver.measure(samples, number + 1000)
            finally:
                proc.terminate()
                _, stderr = proc.communicate(timeout=30)
            rows.append(row(name, answers, samples, step_rate(stderr), counted))
    finally:
        driver.close()
        if master is not None:
            master.terminate()
            master.wait(10)
    return rows


def both(samples: int) -> None:
    """ROS 2 (in a private network namespace) and ROS 1, each in its own venv's process."""
    import json

    ros2 = ROOT / ".venv-ros2" / "bin" / "python"
    ros1 = ROOT / ".venv-ros1" / "bin" / "python"
    me = str(Path(__file__).resolve())
    user = [] if os.geteuid() == 0 else ["--map-root-user"]
    inside = ("ip link set lo up && ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST "
              "ROS_DOMAIN_ID=$((RANDOM % 100 + 1)) exec \"$0\" \"$@\"")
    runs = [(2, ros2, ["unshare", "--net", "--fork", *user, "bash", "-c", inside, str(ros2),
                       me, "--ros2", "--json", "--samples", str(samples)]),
            (1, ros1, [str(ros1), me, "--ros1", "--json", "--samples", str(samples)])]
    for version, python, command in runs:
        if not python.exists():
            print(f"ROS {version}: no {python} (make test-ros builds it)")
            continue
        done = subprocess.run(command, stdout=subprocess.PIPE, text=True, cwd=ROOT)
        if done.returncode != 0:
            print(f"ROS {version}: the benchmark failed (status {done.returncode})")
            continue
        print("\n".join(render(version, json.loads(done.stdout))), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--ros2", action="store_true")
    group.add_argument("--ros1", action="store_true")
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args()
    if not (args.ros2 or args.ros1):
        both(args.samples)
        return
    import json

    version = 2 if args.ros2 else 1
    rows = measure_version(version, args.samples)
    print(json.dumps(rows) if args.json else "\n".join(render(version, rows)), flush=True)


if __name__ == "__main__":
    main()
