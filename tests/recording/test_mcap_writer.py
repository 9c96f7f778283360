"""The recording's MCAP writer writes the very file `mcap.writer.Writer` writes."""

from __future__ import annotations

import io
import json
import random

import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from lrp.recording.mcap_writer import ChunkedWriter


def calls(seed: int, messages: int) -> list[tuple]:
    """A run's writer calls: schemas and channels first, then messages of varied size on
    them (times that never go back, several at one instant), a channel added mid-run."""
    rng = random.Random(seed)
    made: list[tuple] = [("schema", f"s{n}", "jsonschema", json.dumps({"n": n}).encode())
                         for n in (1, 2, 3)]
    made += [("channel", f"/topic/{n}", "json", 1 + n % 3) for n in range(5)]
    time = 0
    for number in range(messages):
        time += rng.choice((0, 0, 10_000_000, 12_345))
        if number == messages // 2:
            made.append(("channel", "/late", "json", 2))
        channels = 6 if number > messages // 2 else 5
        data = json.dumps({"t": time / 1e6, "value": "x" * rng.randrange(0, 300)}).encode()
        made.append(("message", rng.randrange(1, channels + 1), time, data))
    return made


def written(writer, made: list[tuple]) -> None:
    writer.start(profile="lrp", library="lrp recorder")
    for call in made:
        if call[0] == "schema":
            writer.register_schema(name=call[1], encoding=call[2], data=call[3])
        elif call[0] == "channel":
            writer.register_channel(topic=call[1], message_encoding=call[2],
                                    schema_id=call[3])
        else:
            _, channel, time, data = call
            writer.add_message(channel, log_time=time, data=data, publish_time=time)
    writer.finish()


@pytest.mark.parametrize(("seed", "messages", "chunk_size"),
                         [(1, 3000, 256 * 1024), (2, 5000, 4096), (3, 1, 1024), (4, 0, 1024),
                          (5, 400, 10)])
@pytest.mark.parametrize("compression", ["zstd", ""])
def test_the_file_is_the_one_mcap_writes_byte_for_byte(seed, messages, chunk_size, compression):
    made = calls(seed, messages)
    theirs, ours = io.BytesIO(), io.BytesIO()
    written(Writer(theirs, chunk_size=chunk_size, compression=CompressionType.ZSTD
                   if compression else CompressionType.NONE), made)
    written(ChunkedWriter(ours, chunk_size=chunk_size, compression=compression), made)
    assert ours.getvalue() == theirs.getvalue()


def test_mcap_reads_it_back_with_its_crcs_and_its_index():
    made = calls(6, 2000)
    stream = io.BytesIO()
    written(ChunkedWriter(stream, chunk_size=8192), made)
    stream.seek(0)
    assert sum(1 for _ in StreamReader(stream, validate_crcs=True).records) > 2000
    stream.seek(0)
    sent = [(call[1], call[3]) for call in made if call[0] == "message"]
    read = [(channel.id, message.data) for _, channel, message in
            make_reader(stream).iter_messages(log_time_order=False)]
    assert read == sent
