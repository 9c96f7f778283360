"""Reading an lrp recording back: programs, steps, sensor series and the recorded records.

The file is read as a stream, record by record, so a recording cut short (the process was
killed) yields everything up to its last complete chunk; `Recording.complete` says whether
the file had its end. A file that is not MCAP, or not an lrp recording, raises
`RecordingError` with one line.

Reading is the larger part of a replay, so it takes the short way through the file: it
walks the MCAP records itself (opcode, length, body), skips the message indexes and every
message of a channel the replay does not use (variables, motor commands, poses) without
looking inside it, and decodes the JSON of each channel it keeps in one go, as one array.
The `mcap` package wrote the file and reads its rarer records (channels).
"""

from __future__ import annotations

import json
import os
import stat
import struct
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import IO, Any

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel

from . import channels as ch

NEEDED = frozenset({ch.PROGRAM, ch.STEP, ch.RECORD, *ch.SENSORS, ch.ROS_NODE, ch.ROS_PARAM})
_ROS_READS = ch.ROS_READ + "/"
MAGIC = b"\x89MCAP0\r\n"  # the start (and end) of every MCAP file
_MAGIC = len(MAGIC)
_RECORD = struct.Struct("<BQ")  # a record's opcode and the length of its body
_CHUNK = struct.Struct("<QQQII")  # start and end time, uncompressed size, crc, compression
_LENGTH = struct.Struct("<Q")
_CHANNEL_ID = struct.Struct("<H")
_MESSAGE_START = struct.Struct("<BQH")  # a message's opcode, length and channel id
_MESSAGE, _CHANNEL = int(Opcode.MESSAGE), int(Opcode.CHANNEL)  # plain ints: no enum lookups
_MESSAGE_HEAD = 2 + 4 + 8 + 8  # channel id, sequence, log time, publish time; then data
_ENDS = frozenset({Opcode.DATA_END, Opcode.FOOTER})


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


class _Messages:
    """The decoded messages of the channels a replay needs, by topic, in file order (the
    reads of every ROS topic in one list, `ch.ROS_READ`)."""

    def __init__(self) -> None:
        self.by_topic: dict[str, list[Any]] = {}
        self.kept: dict[int, str] = {}  # channel id -> the topic its messages go to
        self.channels = 0
        self.complete = False

    def channel(self, body: bytes) -> int:
        """A channel record: keep its messages if the replay needs them; its id."""
        record = Channel.read(ReadDataStream(BytesIO(body)))
        self.channels += 1
        topic = record.topic
        if topic.startswith(_ROS_READS):
            self.kept[record.id] = ch.ROS_READ
        elif topic in NEEDED:
            self.kept[record.id] = topic
        else:
            self.kept.pop(record.id, None)
        return int(record.id)

    def message(self, body: bytes) -> None:
        """A message outside a chunk."""
        topic = self.kept.get(_CHANNEL_ID.unpack_from(body)[0])
        if topic is not None:
            self.by_topic.setdefault(topic, []).append(json.loads(body[_MESSAGE_HEAD:]))

    def chunk(self, records: bytes) -> None:
        """The records of one (decompressed) chunk: channels, schemas and messages. In a
        chunk damaged somewhere (a record that runs past its end, JSON that does not
        decode), the messages before the damage; then ValueError: the file ends there."""
        try:
            found = self._walk(records)
            # each channel's in order (of several ROS topics, one after the other: `topics`
            # keeps them apart again, and a name the program reads is on one channel)
            decoded = [(self.kept[channel], _decoded(data)) for channel, data in found.items()]
        except (ValueError, struct.error):
            self._salvage(records)
            raise
        for topic, messages in decoded:
            self.by_topic.setdefault(topic, []).extend(messages)

    def _walk(self, records: bytes) -> dict[int, list[bytes]]:
        """The data of the messages of each kept channel in `records`, by channel id."""
        found: dict[int, list[bytes]] = {channel: [] for channel in self.kept}
        unpack = _MESSAGE_START.unpack_from
        position, size = 0, len(records)
        last = size - _MESSAGE_START.size  # after it, a record too short to be a message
        while position < size:
            if position <= last:
                opcode, length, channel = unpack(records, position)
            else:
                (opcode, length), channel = _RECORD.unpack_from(records, position), 0
            body = position + 9
            position = body + length
            if opcode == _MESSAGE:
                data = found.get(channel)
                if data is not None:
                    data.append(records[body + _MESSAGE_HEAD:position])
            elif opcode == _CHANNEL:
                channel = self.channel(records[body:position])
                if channel in self.kept:
                    found.setdefault(channel, [])
        if position != size:
            raise ValueError("a record runs past the end of its chunk")
        return {channel: data for channel, data in found.items() if data}

    def _salvage(self, records: bytes) -> None:
        """The messages of a damaged chunk before the damage, one by one, in file order."""
        position, size = 0, len(records)
        while position + 9 <= size:
            opcode, length = _RECORD.unpack_from(records, position)
            body = position + 9
            position = body + length
            if position > size:
                return
            try:
                if opcode == Opcode.MESSAGE:
                    self.message(records[body:position])
                elif opcode == Opcode.CHANNEL:
                    self.channel(records[body:position])
            except (ValueError, struct.error):
                return


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "zstd":
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        return bytes(lz4.frame.decompress(data))
    if compression == "":
        return data
    raise ValueError(f"unknown chunk compression {compression!r}")


def _read(stream: IO[bytes], left: int) -> _Messages:
    """Walk the file's records after the magic (`left` bytes); stop at its end, or where
    it is damaged or cut short (RecordingError there if nothing of an MCAP file came
    before)."""
    messages = _Messages()
    if left <= 0:
        raise RecordingError("not an MCAP recording (nothing after the magic)")
    try:
        while left >= 9:
            opcode, length = _RECORD.unpack(stream.read(9))
            left -= 9
            if length > left:
                raise ValueError(f"it ends inside a record of {length} bytes, {left} left")
            left -= length
            if opcode == Opcode.CHUNK:
                body = stream.read(length)
                _, _, size, _, named = _CHUNK.unpack_from(body)
                compression = body[32:32 + named].decode()
                start = 32 + named + 8
                (stored,) = _LENGTH.unpack_from(body, start - 8)
                if start + stored > length:
                    raise ValueError("a chunk's records run past its end")
                messages.chunk(_decompress(compression, body[start:start + stored], size))
            elif opcode == Opcode.MESSAGE:
                messages.message(stream.read(length))
            elif opcode == Opcode.CHANNEL:
                messages.channel(stream.read(length))
            else:  # the header, message indexes, the summary: nothing a replay needs
                if opcode in _ENDS:
                    messages.complete = True
                    if opcode == Opcode.FOOTER:
                        break
                stream.seek(length, os.SEEK_CUR)
        else:
            if left > 0:
                raise ValueError("it ends inside a record")
    except (ValueError, struct.error, zstandard.ZstdError) as error:
        # a damaged or cut-short file ends here, whatever broke
        if not messages.channels:
            raise RecordingError(f"not an MCAP recording ({error})") from None
    return messages


def _decoded(data: list[bytes]) -> list[Any]:
    """The JSON messages `data`, decoded as one array (one call, not one per message)."""
    decoded = json.loads(b"[" + b",".join(data) + b"]")
    if not isinstance(decoded, list) or len(decoded) != len(data):  # "1,2" is not a message
        raise ValueError("a message is not one JSON value")
    return decoded


def read_recording(path: str | Path) -> Recording:
    """Read `path`; RecordingError (one line) if it is not an lrp recording."""
    try:
        with open(path, "rb") as stream:
            if stream.read(_MAGIC) != MAGIC:
                raise RecordingError(f"{path}: not an MCAP file (it does not start with the "
                                     "MCAP magic)")
            if stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                left = os.fstat(stream.fileno()).st_size - _MAGIC
                body: IO[bytes] = stream
            else:  # a pipe, a FIFO: no size to know, no seeking
                data = stream.read()
                left, body = len(data), BytesIO(data)
            try:
                messages = _read(body, left)
            except RecordingError as error:
                raise RecordingError(f"{path}: {error}") from None
    except OSError as error:
        raise RecordingError(f"{path}: cannot read: {error.strerror or error}") from None
    try:
        return _recording(messages)
    except RecordingError as error:
        raise RecordingError(f"{path}: {error}") from None


def _recording(messages: _Messages) -> Recording:
    data = messages.by_topic
    recording = Recording(complete=messages.complete)
    programs = data.get(ch.PROGRAM, [])
    if not programs:
        raise RecordingError(f"not an lrp recording (no {ch.PROGRAM} channel)")
    first = programs[0]
    recording.format = int(first.get("format", 1))
    clock = first.get("clock")
    recording.start_clock = [float(t) for t in clock] if clock else None
    for message in programs:
        recording.robot = recording.robot or bool(message.get("robot"))
        recording.programs.append(ProgramVersion(
            int(message["version"]), int(message["step"]), float(message["t"]),
            str(message["text"]), str(message.get("filename", "<program>"))))
    steps = data.get(ch.STEP, [])
    recording.steps = [(int(m["step"]), float(m["start"]), float(m["end"])) for m in steps]
    recording.step_clocks = [None if (c := m.get("clock")) is None else [float(t) for t in c]
                             for m in steps]
    for topic in ch.SENSORS:
        if data.get(topic):
            recording.sensors[topic] = _series(topic, data[topic])
    recording.records = data.get(ch.RECORD, [])
    for message in data.get(ch.ROS_NODE, []):
        recording.ros = message
    for message in data.get(ch.ROS_PARAM, []):
        recording.params.setdefault(str(message["name"]), message.get("value"))
    for message in data.get(ch.ROS_READ, []):  # a topic's value, as read
        recording.topics.setdefault(str(message["name"]), []).append((
            float(message["t"]), int(message.get("reads", 0)),
            (message["message"], float(message.get("received", message["t"])),
             int(message.get("count", 0)))))
    return recording


def _series(topic: str, messages: list[dict[str, Any]]) -> list[tuple[float, Any]]:
    if topic == ch.POSE_READ:
        return [(float(m["t"]), (m["x"], m["y"], m["theta"])) for m in messages]
    return [(float(m["t"]), m["value"]) for m in messages]
