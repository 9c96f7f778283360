"""The MCAP writer of a recording: the file `mcap.writer.Writer` writes, at a smaller cost
per message.

A recording writes three or four messages a step, and `mcap.writer.Writer` spends about
10 µs of Python on each (a record object, a dozen small writes to a buffer, per-message
statistics). `ChunkedWriter` writes the same file, byte for byte (a test holds it to that):
a message is one struct pack and two appends to the open chunk, its index entry one more;
the statistics are summed up once a chunk, and a chunk's message index is packed at once.
Every other record (header, schemas, channels, chunks, the summary, the footer) is the
`mcap` package's own record class writing itself. Chunks are written out as soon as they
are full, so memory stays flat and a process killed mid-run leaves every chunk before the
open one.
"""

from __future__ import annotations

import struct
import zlib
from itertools import chain
from typing import IO

import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
# a message record: opcode, length; channel id, sequence, log time, publish time; its data
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
_FOOTER_START = struct.Struct("<BQQQ")  # the footer's bytes its crc covers


def _message_index(channel_id: int, entries: list[tuple[int, int]]) -> bytes:
    """`MessageIndex(channel_id, entries)` as written, in one pack (its `write` makes two
    calls per entry: the index of a chunk has thousands)."""
    size = 16 * len(entries)
    return struct.pack(f"<BQHI{2 * len(entries)}Q", Opcode.MESSAGE_INDEX, 2 + 4 + size,
                       channel_id, size, *chain.from_iterable(entries))


def _written(*records: McapRecord) -> bytes:
    builder = RecordBuilder()
    for record in records:
        record.write(builder)
    data: bytes = builder.end()  # type: ignore[no-untyped-call]
    return data


class ChunkedWriter:
    """Writes one MCAP file to `stream`: chunks of about `chunk_size` bytes compressed
    with zstd (or not: ``compression=""``), message indexes, and the summary at the end
    (the choices `mcap.writer.Writer` makes by default).

    Lifecycle: `start`, then `register_schema`, `register_channel` and `add_message` in
    any order (a channel before its messages), then `finish` (the stream stays open)."""

    def __init__(self, stream: IO[bytes], chunk_size: int, compression: str = "zstd") -> None:
        if compression not in ("zstd", ""):
            raise ValueError(f"compression 'zstd' or '', not {compression!r}")
        self._stream = stream
        self._chunk_size = chunk_size
        self._compression = compression
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunk = bytearray()  # the open chunk's records
        self._indexes: dict[int, list[tuple[int, int]]] = {}  # its (log time, offset)s
        self._chunk_indexes: list[ChunkIndex] = []
        self._statistics = Statistics(
            attachment_count=0, channel_count=0, channel_message_counts={}, chunk_count=0,
            message_count=0, metadata_count=0, message_start_time=0, message_end_time=0,
            schema_count=0)
        self._position = 0

    def _write(self, data: bytes) -> None:
        self._stream.write(data)
        self._position += len(data)

    def start(self, profile: str, library: str) -> None:
        self._position = self._stream.tell()
        self._write(MAGIC + _written(Header(profile=profile, library=library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas[schema.id] = schema
        self._statistics.schema_count += 1
        self._add(_written(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic, schema_id=schema_id,
                          message_encoding=message_encoding, metadata={})
        self._channels[channel.id] = channel
        self._statistics.channel_count += 1
        self._add(_written(channel))
        return channel.id

    def _add(self, record: bytes) -> None:
        self._chunk += record
        if len(self._chunk) > self._chunk_size:
            self._finish_chunk()

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        chunk = self._chunk
        entries = self._indexes.get(channel_id)
        if entries is None:
            entries = self._indexes[channel_id] = []
        entries.append((log_time, len(chunk)))
        chunk += _MESSAGE.pack(Opcode.MESSAGE, _MESSAGE_FIELDS + len(data), channel_id,
                               sequence, log_time, publish_time)
        chunk += data
        if len(chunk) > self._chunk_size:
            self._finish_chunk()

    def _finish_chunk(self) -> None:
        """Write the open chunk and its message indexes out (unless it has no message)."""
        indexes = self._indexes
        if not indexes:
            return
        data = bytes(self._chunk)
        self._chunk = bytearray()
        self._indexes = {}
        start = min(time for entries in indexes.values() for time, _ in entries)
        end = max(time for entries in indexes.values() for time, _ in entries)
        self._count(indexes, start, end)
        stored = zstandard.compress(data) if self._compression == "zstd" else data
        chunk = _written(Chunk(compression=self._compression, data=stored,
                               message_start_time=start, message_end_time=end,
                               uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data)))
        chunk_start = self._position
        self._write(chunk)
        offsets, records = {}, bytearray()
        for channel_id, entries in indexes.items():
            offsets[channel_id] = self._position + len(records)
            records += _message_index(channel_id, entries)
        self._write(bytes(records))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=start, message_end_time=end, chunk_start_offset=chunk_start,
            chunk_length=len(chunk), message_index_offsets=offsets,
            message_index_length=len(records), compression=self._compression,
            compressed_size=len(stored), uncompressed_size=len(data)))

    def _count(self, indexes: dict[int, list[tuple[int, int]]], start: int, end: int) -> None:
        """Add a chunk's messages to the statistics (as if counted one by one)."""
        statistics = self._statistics
        counts = statistics.channel_message_counts
        first = statistics.message_count == 0
        for channel_id, entries in indexes.items():
            counts[channel_id] = counts.get(channel_id, 0) + len(entries)
            statistics.message_count += len(entries)
        statistics.chunk_count += 1
        statistics.message_start_time = start if first else min(
            start, statistics.message_start_time)
        statistics.message_end_time = max(end, statistics.message_end_time)

    def finish(self) -> None:
        """The last chunk, the end of the data, the summary and the footer."""
        self._finish_chunk()
        self._write(_written(DataEnd(data_section_crc=0)))
        summary_start = self._position
        groups: list[tuple[Opcode, list[McapRecord]]] = [
            (Opcode.SCHEMA, list(self._schemas.values())),
            (Opcode.CHANNEL, list(self._channels.values())),
            (Opcode.STATISTICS, [self._statistics]),
            (Opcode.CHUNK_INDEX, list(self._chunk_indexes)),
            (Opcode.ATTACHMENT_INDEX, []), (Opcode.METADATA_INDEX, [])]
        summary = bytearray()
        offsets = []
        for opcode, records in groups:
            group = _written(*records)
            offsets.append(SummaryOffset(group_opcode=opcode,
                                         group_start=summary_start + len(summary),
                                         group_length=len(group)))
            summary += group
        offsets_start = summary_start + len(summary)
        summary += _written(*offsets)
        crc = zlib.crc32(_FOOTER_START.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                            offsets_start), zlib.crc32(summary))
        self._write(bytes(summary))
        self._write(_written(Footer(summary_start=summary_start,
                                    summary_offset_start=offsets_start, summary_crc=crc)))
        self._write(MAGIC)
