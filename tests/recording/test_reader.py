"""Reading a recording walks the MCAP records itself: whatever the `mcap` package writes
(chunks compressed with zstd, lz4 or not at all, or no chunks) reads back the same; a
message that does not decode ends the file there, as a cut would."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mcap.writer import CompressionType, Writer

from lrp.recording import RecordingError, read_recording
from lrp.recording import channels as ch

PROGRAM = "(machine m (state a)) (spawn m a)"


def write(path: Path, steps: int, *, damaged: int | None = None, **options) -> None:
    """A small recording: the program, `steps` steps with a range read in each (the
    message of step `damaged` is not JSON), and variables a replay does not read."""
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=2048, **options)
        writer.start(profile=ch.PROFILE, library="test")
        ids = {}
        for topic in (ch.PROGRAM, ch.STEP, ch.RANGE, ch.VARIABLES):
            name, schema = ch.SCHEMAS[topic]
            schema_id = writer.register_schema(name=name, encoding="jsonschema",
                                               data=json.dumps(schema).encode())
            ids[topic] = writer.register_channel(topic=topic, message_encoding="json",
                                                 schema_id=schema_id)

        def add(topic: str, time_ms: float, message: dict | bytes) -> None:
            data = message if isinstance(message, bytes) else ch.encode({"t": time_ms,
                                                                         **message})
            stamp = round(time_ms * 1e6)
            writer.add_message(ids[topic], log_time=stamp, publish_time=stamp, data=data)

        add(ch.PROGRAM, 0.0, {"version": 1, "step": 0, "text": PROGRAM, "format": 2,
                              "robot": True})
        for step in range(1, steps + 1):
            start = (step - 1) * 10.0
            add(ch.RANGE, start, {"value": step * 0.5})
            add(ch.VARIABLES, start, {"step": step, "globals": {"n": step}, "instances": {}})
            add(ch.STEP, start, b"{not json" if step == damaged else
                {"step": step, "start": start, "end": start + 10.0})
        writer.finish()


@pytest.mark.parametrize("options", [
    {"compression": CompressionType.ZSTD}, {"compression": CompressionType.LZ4},
    {"compression": CompressionType.NONE}, {"use_chunking": False}])
def test_every_way_mcap_writes_a_file_reads_back_the_same(tmp_path, options):
    path = tmp_path / "run.mcap"
    write(path, 300, **options)
    recording = read_recording(path)
    assert recording.complete and recording.robot and recording.format == 2
    assert [p.text for p in recording.programs] == [PROGRAM]
    assert recording.steps == [(s, (s - 1) * 10.0, s * 10.0) for s in range(1, 301)]
    assert recording.sensors == {ch.RANGE: [((s - 1) * 10.0, s * 0.5) for s in range(1, 301)]}
    assert recording.step_clocks == [None] * 300


def test_a_message_that_does_not_decode_ends_the_recording_there(tmp_path):
    path = tmp_path / "damaged.mcap"
    write(path, 300, damaged=200, compression=CompressionType.NONE)
    recording = read_recording(path)
    assert not recording.complete
    assert [step for step, _, _ in recording.steps] == list(range(1, 200))


def test_a_file_with_only_the_magic_is_not_a_recording(tmp_path):
    path = tmp_path / "magic.mcap"
    path.write_bytes(b"\x89MCAP0\r\n")
    with pytest.raises(RecordingError, match="not an MCAP recording"):
        read_recording(path)


def test_a_recording_reads_from_a_pipe_too(tmp_path):
    import os
    import threading

    path = tmp_path / "run.mcap"
    write(path, 50)
    fifo = tmp_path / "fifo.mcap"
    os.mkfifo(fifo)
    feeder = threading.Thread(target=lambda: fifo.write_bytes(path.read_bytes()))
    feeder.start()
    try:
        recording = read_recording(fifo)
    finally:
        feeder.join()
    assert recording.complete and recording.steps == read_recording(path).steps
