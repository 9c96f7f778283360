"""The channels of an lrp recording: topic names and the JSON schema of each.

Every message is a JSON object with its time `t` in interpreter milliseconds; the MCAP log
time is the same instant in nanoseconds. Sensor channels hold every value the program read,
in the order it read them; `/lrp/variables` holds, after each step, only the values that
changed.
"""

from __future__ import annotations

import json
from typing import Any

PROFILE = "lrp"
# The recording's format, in `/lrp/program`: 2 adds `clock` to `/lrp/program` (the start)
# and `/lrp/step` on clocks that move by themselves (ROS time, real time): every clock
# reading the interpreter took, in interpreter ms and in order. A file without it is 1.
FORMAT = 2
LIBRARY = "lrp recorder"

PROGRAM = "/lrp/program"
STEP = "/lrp/step"
RECORD = "/lrp/record"
NOTIFICATION = "/lrp/notification"
VARIABLES = "/lrp/variables"
LIGHT = "/sensor/light"
BUMPER = "/sensor/bumper"
RANGE = "/sensor/range"
POSE_READ = "/sensor/pose"
POSE = "/robot/pose"
COMMAND = "/robot/command"

SENSORS = (LIGHT, BUMPER, RANGE, POSE_READ)

# ROS runs: the node, the parameters read, and one channel per topic the program read
# (ROS_READ + the topic's graph name) or published on (ROS_PUBLISH + graph name), whose
# schemas are made from the message types (`lrp.recording.ros_topics`).
ROS_NODE = "/ros/node"
ROS_PARAM = "/ros/param"
ROS_READ = "/ros/read"
ROS_PUBLISH = "/ros/publish"

_TIME = {"type": "number", "description": "interpreter time, ms"}
_CLOCK = {"type": "array", "items": _TIME,
          "description": "the clock readings the interpreter took, in order (format 2)"}


def schema(title: str, properties: dict[str, Any], required: list[str]) -> dict[str, Any]:
    """A JSON schema of an lrp message: an object with its time `t` and `properties`."""
    return _schema(title, properties, required)


def _schema(title: str, properties: dict[str, Any], required: list[str]) -> dict[str, Any]:
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title,
            "type": "object", "properties": {"t": _TIME, **properties},
            "required": ["t", *required]}


SCHEMAS: dict[str, tuple[str, dict[str, Any]]] = {
    PROGRAM: ("lrp.Program", _schema("lrp.Program", {
        "version": {"type": "integer"}, "step": {"type": "integer"},
        "filename": {"type": "string"}, "text": {"type": "string"},
        "update": {"type": ["object", "null"]},
        "format": {"type": "integer", "description": "recording format (absent: 1)"},
        "clock": _CLOCK,
    }, ["version", "step", "text"])),
    STEP: ("lrp.Step", _schema("lrp.Step", {
        "step": {"type": "integer"}, "start": _TIME, "end": _TIME, "clock": _CLOCK,
    }, ["step", "start", "end"])),
    RECORD: ("lrp.Record", _schema("lrp.Record", {
        "kind": {"type": "string"}, "instance": {"type": "string"},
        "name": {"type": "string"}, "from": {"type": "string"}, "to": {"type": "string"},
        "state": {"type": "string"}, "message": {"type": "string"},
        "step": {"type": "integer"},
    }, ["kind", "instance"])),
    NOTIFICATION: ("lrp.Notification", _schema("lrp.Notification", {
        "notification": {"type": "string"}, "severity": {"type": "string"},
        "instance": {"type": "string"}, "message": {"type": "string"},
        "line": {"type": ["integer", "null"]}, "column": {"type": ["integer", "null"]},
    }, ["notification", "message"])),
    VARIABLES: ("lrp.Variables", _schema("lrp.Variables", {
        "step": {"type": "integer"},
        "globals": {"type": "object", "description": "changed globals: name -> value"},
        "instances": {"type": "object",
                      "description": "instance path -> {changed variable: value}"},
    }, ["step", "globals", "instances"])),
    LIGHT: ("lrp.Light", _schema("lrp.Light", {"value": {"type": "integer"}}, ["value"])),
    BUMPER: ("lrp.Bumper", _schema("lrp.Bumper", {"value": {"type": "boolean"}}, ["value"])),
    RANGE: ("lrp.Range", _schema("lrp.Range", {"value": {"type": "number"}}, ["value"])),
    POSE_READ: ("lrp.Pose", _schema("lrp.Pose", {
        "x": {"type": "number"}, "y": {"type": "number"}, "theta": {"type": "number"},
    }, ["x", "y", "theta"])),
    POSE: ("lrp.Pose", _schema("lrp.Pose", {
        "x": {"type": "number"}, "y": {"type": "number"}, "theta": {"type": "number"},
    }, ["x", "y", "theta"])),
    ROS_NODE: ("lrp.RosNode", _schema("lrp.RosNode", {
        "version": {"type": "integer", "description": "ROS 2 or ROS 1"},
        "node": {"type": "string"},
        "origin": {"type": "number", "description": "ROS time (s) at interpreter time 0"},
    }, ["version", "node", "origin"])),
    ROS_PARAM: ("lrp.RosParam", _schema("lrp.RosParam", {
        "name": {"type": "string"}, "value": {},
    }, ["name"])),
    COMMAND: ("lrp.Command", _schema("lrp.Command", {
        "wheel": {"type": "string"}, "travel": {"type": "number"},
        "stop": {"type": "boolean"},
    }, ["wheel"])),
}


_ENCODER = json.JSONEncoder(default=repr, separators=(",", ":"))  # made once, not per message


def encode(message: dict[str, Any]) -> bytes:
    """`message` as compact JSON (repr text for what JSON cannot hold)."""
    return _ENCODER.encode(message).encode()
