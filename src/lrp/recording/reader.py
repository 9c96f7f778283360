"""Reading an lrp recording back: programs, steps, sensor series and the recorded records.

The file is read as a stream, record by record, so a recording cut short (the process was
killed) yields everything up to its last complete chunk; `Recording.complete` says whether
the file had its end. A file that is not MCAP, or not an lrp recording, raises
`RecordingError` with one line.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Channel, Chunk, DataEnd, Footer, Message
from mcap.stream_reader import StreamReader, breakup_chunk

from . import channels as ch

NEEDED = frozenset({ch.PROGRAM, ch.STEP, ch.RECORD, *ch.SENSORS, ch.ROS_NODE, ch.ROS_PARAM})
_ROS_READS = ch.ROS_READ + "/"


class RecordingError(Exception):
    """The file cannot be replayed; ``str()`` is one line."""


@dataclass(frozen=True, slots=True)
class ProgramVersion:
    version: int
    step: int  # steps taken when it was applied (0: the start)
    time: float
    text: str
    filename: str


@dataclass
class Recording:
    """What a recording holds, in order."""

    programs: list[ProgramVersion] = field(default_factory=list)
    steps: list[tuple[int, float, float]] = field(default_factory=list)  # step, start, end
    sensors: dict[str, list[tuple[float, Any]]] = field(default_factory=dict)
    records: list[dict[str, Any]] = field(default_factory=list)
    complete: bool = False
    robot: bool = False  # recorded on a robot: replay binds its devices
    ros: dict[str, Any] | None = None  # recorded as a ROS node: version, node, origin
    # topic as the program names it -> (time, reads so far, (message, received, count))
    topics: dict[str, list[tuple[float, int, tuple[Any, float, int]]]] = field(
        default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)  # the first value read of each
    format: int = 1  # the recording's format (`channels.FORMAT`)
    # format 2 on a clock that moves by itself: the clock readings (interpreter ms) of the
    # start, and of each step (parallel to `steps`); None where not recorded
    start_clock: list[float] | None = None
    step_clocks: list[list[float] | None] = field(default_factory=list)

    def transitions(self) -> list[dict[str, Any]]:
        return [r for r in self.records if r.get("kind") == "transition"]


def _messages(stream: Any) -> tuple[list[tuple[str, dict[str, Any]]], bool]:
    """(topic, message) in file order; and whether the file ended properly."""
    topics: dict[int, str] = {}
    found: list[tuple[str, dict[str, Any]]] = []
    complete = False

    def take(record: Any) -> None:
        if isinstance(record, Channel):
            topics[record.id] = record.topic
        elif isinstance(record, Message):
            topic = topics.get(record.channel_id)
            if topic in NEEDED or (topic is not None and topic.startswith(_ROS_READS)):
                # the replay's inputs and the behaviour to compare with
                found.append((topic, json.loads(record.data)))

    reader = StreamReader(stream, skip_magic=False)
    try:
        for record in reader.records:
            if isinstance(record, Chunk):
                for inner in breakup_chunk(record):
                    take(inner)
            elif isinstance(record, DataEnd | Footer):
                complete = True
            else:
                take(record)
    except Exception as error:  # noqa: BLE001 - a damaged file ends here, whatever broke
        if not found and not topics:
            raise RecordingError(f"not an MCAP recording ({error})") from None
    return found, complete


def read_recording(path: str | Path) -> Recording:
    """Read `path`; RecordingError (one line) if it is not an lrp recording."""
    try:
        with open(path, "rb") as stream:
            head = stream.read(8)
            if head[:5] != b"\x89MCAP":
                raise RecordingError(f"{path}: not an MCAP file (it does not start with the "
                                     "MCAP magic)")
            stream.seek(0)
            try:
                messages, complete = _messages(stream)
            except RecordingError as error:
                raise RecordingError(f"{path}: {error}") from None
    except OSError as error:
        raise RecordingError(f"{path}: cannot read: {error.strerror or error}") from None
    recording = Recording(complete=complete)
    for topic, message in messages:
        if topic == ch.PROGRAM:
            recording.robot = recording.robot or bool(message.get("robot"))
            if not recording.programs:
                recording.format = int(message.get("format", 1))
                clock = message.get("clock")
                recording.start_clock = [float(t) for t in clock] if clock else None
            recording.programs.append(ProgramVersion(
                int(message["version"]), int(message["step"]), float(message["t"]),
                str(message["text"]), str(message.get("filename", "<program>"))))
        elif topic == ch.STEP:
            recording.steps.append((int(message["step"]), float(message["start"]),
                                    float(message["end"])))
            clock = message.get("clock")
            recording.step_clocks.append([float(t) for t in clock]
                                         if clock is not None else None)
        elif topic in ch.SENSORS:
            value = message["value"] if topic != ch.POSE_READ else (
                message["x"], message["y"], message["theta"])
            recording.sensors.setdefault(topic, []).append((float(message["t"]), value))
        elif topic == ch.RECORD:
            recording.records.append(message)
        elif topic == ch.ROS_NODE:
            recording.ros = message
        elif topic == ch.ROS_PARAM:
            recording.params.setdefault(str(message["name"]), message.get("value"))
        else:  # a topic's value, as the program read it
            recording.topics.setdefault(str(message["name"]), []).append((
                float(message["t"]), int(message.get("reads", 0)),
                (message["message"], float(message.get("received", message["t"])),
                 int(message.get("count", 0)))))
    if not recording.programs:
        raise RecordingError(f"{path}: not an lrp recording (no {ch.PROGRAM} channel)")
    return recording
