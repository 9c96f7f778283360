"""``lrp run --rosN --record run.mcap`` and ``lrp replay`` of it without ROS (issue 9).

The run reads a topic another process publishes and publishes commands; the recording has
a channel per topic with JSON messages under JSON schemas. The replay runs in a process
that cannot import ROS at all and reproduces the recorded transitions exactly.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from .conftest import ROOT, lrp_args, ros_flag

pytestmark = [pytest.mark.ros2, pytest.mark.ros1]

# `sent`: wait publishes at least once before t-dark can fire. On a loaded machine three
# readings can arrive before the first step, which then took t-dark at once (seen).
PROGRAM = """
(var light := [ros.subscriber("/rec_light", "std_msgs/Int32")])
(var cmd := [ros.publisher("/rec_cmd", "geometry_msgs/Twist")])
(var seen := [None])
(var sent := [0])
(machine m
  (state wait (running [cmd.publish(linear={"x": 0.1}); sent = sent + 1]))
  (state dark (onentry [seen = light.value.data; cmd.publish(angular={"z": 1.0 * light.count})]))
  (event isdark [(sent > 0 and light.value is not None and light.value.data < 100
                  and light.count >= 3)])
  (on isdark wait -> dark t-dark))
(spawn m wait)
"""

# Run lrp with every ROS module unimportable: the replay must not need ROS.
NO_ROS = """
import sys
class NoRos:
    def find_spec(self, name, path=None, target=None):
        top = name.split(".")[0]
        if top in ("rclpy", "rospy", "genpy", "actionlib") or top.endswith("_msgs"):
            raise ImportError("no ROS here: " + name)
        return None
sys.meta_path.insert(0, NoRos())
sys.argv = ["lrp", *sys.argv[1:]]
from lrp.cli import main
try:
    main()
finally:
    loaded = [m for m in sys.modules if m.split(".")[0] in ("rclpy", "rospy")]
    print("ROS modules loaded:", loaded, file=sys.stderr)
"""


def messages(path):
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        schemas = {c.topic: s for s, c, _ in reader.iter_messages()}
    with open(path, "rb") as stream:
        found: dict[str, list[dict]] = {}
        for _, channel, message in make_reader(stream).iter_messages():
            found.setdefault(channel.topic, []).append(json.loads(message.data))
    return found, schemas


def replay(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", NO_ROS, "replay", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_a_ros_run_records_its_topics_and_replays_without_ros(peer, spawn, write, tmp_path):
    peer("publish", "/rec_light", "42")
    recording = tmp_path / "run.mcap"
    trace = tmp_path / "trace.jsonl"
    run = spawn(*lrp_args("run", write(PROGRAM), ros_flag(), "--record", str(recording),
                          "--until", "m/dark", "--duration", "60", "--trace", str(trace),
                          "-q"))
    assert run.wait() == 0, run.stderr
    found, schemas = messages(recording)
    reads = found["/ros/read/rec_light"]
    assert {r["message"]["data"] for r in reads} == {42}
    assert [r["count"] for r in reads] == sorted(r["count"] for r in reads)
    assert reads[-1]["count"] >= 3 and all(r["received"] <= r["t"] for r in reads)
    assert found["/ros/node"][0]["version"] == int(ros_flag()[-1])
    published = found["/ros/publish/rec_cmd"]
    assert published[0]["message"]["linear"] == {"x": 0.1, "y": 0.0, "z": 0.0}
    assert published[-1]["message"]["angular"]["z"] == float(reads[-1]["count"])
    schema = json.loads(schemas["/ros/read/rec_light"].data)
    assert schema["properties"]["message"]["properties"] == {"data": {"type": "integer"}}
    twist = json.loads(schemas["/ros/publish/rec_cmd"].data)["properties"]["message"]
    assert twist["properties"]["linear"]["properties"]["x"] == {"type": "number"}

    same = replay(str(recording), "--speed", "max")
    assert same.returncode == 0, same.stderr
    assert "same behaviour: 1 transitions" in same.stderr, same.stderr
    assert "ROS modules loaded: []" in same.stderr
    recorded = [r for r in map(json.loads, trace.read_text().splitlines())
                if r["kind"] == "transition"]
    assert [r["name"] for r in recorded] == ["t-dark"]

    edited = tmp_path / "edited.lrp"
    edited.write_text(PROGRAM.replace("light.count >= 3", "light.count >= 10 ** 6"))
    out = tmp_path / "replayed.jsonl"
    other = replay(str(recording), "--program", str(edited), "--speed", "max",
                   "--trace", str(out))
    assert other.returncode == 0, other.stderr
    assert "t-dark at" in other.stderr and "no longer fires" in other.stderr, other.stderr
    commands = [r for r in map(json.loads, out.read_text().splitlines())
                if r.get("kind") == "command"]
    assert commands and commands[0]["topic"] == "/rec_cmd"
    assert commands[0]["message"] == {"linear": {"x": 0.1}}


# Time-based (ontime) transitions and a topic's value and count decide together; entering
# `dark` creates a subscriber, which takes real (ROS) time inside the block, and time passes
# between steps too. The replay's clock returns the clock readings the run took.
TIMED = """
(var light := [ros.subscriber("/rec_timed", "std_msgs/Int32")])
(var cmd := [ros.publisher("/rec_timed_cmd", "geometry_msgs/Twist")])
(var cycles := [0])
(machine m
  (state wait (running [cmd.publish(linear={"x": 0.1})]))
  (state dark (onentry [probe = ros.subscriber("/rec_timed_probe", "std_msgs/Int32")
                        probe.close()
                        cycles = cycles + 1]))
  (state lit (onentry [cmd.publish(angular={"z": 1.0 * light.count})]))
  (event isdark [light.value is not None and light.value.data < 100 and light.count % 2 == 1])
  (on isdark wait -> dark t-dark)
  (ontime 40 dark -> lit t-lit)
  (ontime 25 lit -> wait t-wait))
(spawn m wait)
"""


def transitions(path):
    return [(r["instance"], r["name"], r["time"])
            for r in map(json.loads, path.read_text().splitlines())
            if r.get("kind") == "transition"]


def test_an_unchanged_program_with_ontime_and_a_topic_replays_exactly(peer, spawn, write,
                                                                        tmp_path):
    peer("publish", "/rec_timed", "42")
    recording = tmp_path / "timed.mcap"
    trace = tmp_path / "trace.jsonl"
    run = spawn(*lrp_args("run", write(TIMED), ros_flag(), "--record", str(recording),
                          "--duration", "4", "--trace", str(trace), "-q"))
    assert run.wait() == 0, run.stderr
    recorded = transitions(trace)
    names = {name for _, name, _ in recorded}
    assert {"t-dark", "t-lit", "t-wait"} <= names and len(recorded) >= 6, recorded
    found, _ = messages(recording)
    assert found["/lrp/program"][0]["format"] == 2
    steps = found["/lrp/step"]
    # every step's clock readings: a step whose blocks and checks read no clock has none
    # (lrp run's loop ticks: no StepRecord, so no reading of its own at the end of a step)
    assert any(step["clock"] for step in steps) and all("clock" in step for step in steps)
    # on ROS time passes between steps: a step starts after the one before ended
    assert any(b["start"] > a["end"] for a, b in zip(steps, steps[1:], strict=False))

    out = tmp_path / "replayed.jsonl"
    same = replay(str(recording), "--speed", "max", "--trace", str(out))
    assert same.returncode == 0, same.stderr
    assert f"same behaviour: {len(recorded)} transitions" in same.stderr, same.stderr
    assert "ROS modules loaded: []" in same.stderr
    assert transitions(out) == recorded  # the same transitions at the very same times
