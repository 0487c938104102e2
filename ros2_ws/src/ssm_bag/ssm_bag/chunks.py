"""An MCAP writer with one open chunk per *stream*, so that large and small messages never
share a chunk.

Why not ``mcap.writer.Writer``: it keeps a single open chunk, so the 16 kB camera frames of
every millisecond sit in the same chunks as the odometry, and a reader of odometry must read
(and, with compression, decompress) every image byte. MCAP allows any chunking (chunks may
overlap in time; the chunk and message indexes say what is where), so here each stream has
its own chunk: ``BagWriter`` puts each image topic in a stream of its own and everything else
in one ``main`` stream. The records themselves are mcap-python's (``mcap.records``); only the
message record, written once per message on the recorder's hot path, is packed here in one
``struct`` call (the same bytes as ``mcap.records.Message.write``).

Layout written: magic, header, then schemas and channels (in the data section, outside any
chunk, so that every chunk that reaches the disk can be attributed even if the file is cut),
then chunks, each followed by its message index records; at ``finish`` the data end, a
summary (schemas, channels, statistics, chunk indexes, metadata indexes), summary offsets,
footer (with the summary CRC) and magic. Crash safety: a chunk, once closed, is written and
handed to the OS (``flush``) at once.
"""
from __future__ import annotations

import struct
from collections import defaultdict
from dataclasses import dataclass, field
from typing import BinaryIO, NamedTuple

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header,
                          Metadata, MetadataIndex, Schema, Statistics, SummaryOffset)

from ssm_bag.chunk_codec import crc32, encoder

MAGIC = b'\x89MCAP0\r\n'
#: message record: opcode, record length, channel id, sequence, log time, publish time
_MESSAGE_HEAD = struct.Struct('<BQHIQQ')
_MESSAGE_FIXED = 2 + 4 + 8 + 8
_MESSAGE_HEAD_SIZE = _MESSAGE_HEAD.size
_MESSAGE_OPCODE = int(Opcode.MESSAGE)
#: message index record: opcode, record length, channel id, byte length of the entries
_INDEX_HEAD = struct.Struct('<BQHI')
_INDEX_OPCODE = int(Opcode.MESSAGE_INDEX)


def message_index_record(channel_id: int, flat: list[int]) -> bytes:
    """A message index record from ``[log time, offset, log time, offset, ...]``: the bytes
    of ``mcap.records.MessageIndex.write`` in two ``struct`` calls instead of two per entry."""
    n = len(flat) * 8
    return (_INDEX_HEAD.pack(_INDEX_OPCODE, 2 + 4 + n, channel_id, n)
            + struct.pack(f'<{len(flat)}Q', *flat))


@dataclass(slots=True)
class _OpenChunk:
    """The records of one stream's open chunk and their message indexes.

    The records are kept as a list of ``bytes`` parts, a message record's head then its
    payload (handed to ``ssm_bag.chunk_codec`` as they are when the chunk closes):
    appending 16 kB camera frames to one ``bytearray`` cost 25 us per frame, most of it
    ``realloc`` copying the growing chunk (other allocations in between keep it from growing
    in place); a list append is well under 1 us.
    """

    #: log time [ns] of the first message (the chunk is made for it)
    start: int
    end: int
    parts: list[bytes] = field(default_factory=list)
    size: int = 0
    #: channel id -> its message index as a flat list: log time, offset, log time, ...
    index: dict[int, list[int]] = field(default_factory=dict)


class ClosedChunk(NamedTuple):
    """A closed chunk ready to be framed: its records and their message indexes.

    ``parts`` are the records as ``bytes`` (one buffer from the native recorder, a list of
    heads and payloads from ``_OpenChunk``); ``indexes`` holds, per channel in the order of
    its first message in the chunk, the channel id, its message count and its message index
    record (``message_index_record``)."""

    start: int
    end: int
    size: int
    parts: list[bytes]
    indexes: list[tuple[int, int, bytes]]


class StreamChunkWriter:
    """Write an MCAP file with one open chunk per stream (see the module docstring).

    Args:
        stream: binary file opened for writing (kept open by ``finish``).
        compression: one of ``ssm_bag.chunk_codec.COMPRESSIONS``.
        profile, library: the header's fields.
    """

    def __init__(self, stream: BinaryIO, compression: str = 'none', *, profile: str = '',
                 library: str = '') -> None:
        self._out = stream
        self._compression, self._encode = encoder(compression)
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunks: dict[str, _OpenChunk] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = defaultdict(int)
        self._start_time: int | None = None
        self._end_time = 0
        self._metadata_count = 0
        rb = RecordBuilder()
        Header(profile=profile, library=library).write(rb)
        self._out.write(MAGIC + rb.end())

    # --- definitions and messages -------------------------------------------------------
    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a schema record; return its id."""
        sid = len(self._schemas) + 1
        self._schemas[sid] = schema = Schema(id=sid, name=name, encoding=encoding, data=data)
        self._write_records([schema])
        return sid

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str]) -> int:
        """Add a channel record; return its id."""
        cid = len(self._channels) + 1
        self._channels[cid] = channel = Channel(id=cid, topic=topic, schema_id=schema_id,
                                                message_encoding=message_encoding,
                                                metadata=dict(metadata))
        self._write_records([channel])
        return cid

    def add_message(self, stream: str, channel_id: int, log_time: int, data: bytes,
                    sequence: int) -> int:
        """Append a message (publish time = log time) to ``stream``'s open chunk; return the
        size of that chunk's records [B]."""
        chunk = self._chunks.get(stream)
        if chunk is None:
            chunk = self._chunks[stream] = _OpenChunk(log_time, log_time)
        offset = chunk.size
        n = len(data)
        parts = chunk.parts
        parts.append(_MESSAGE_HEAD.pack(_MESSAGE_OPCODE, _MESSAGE_FIXED + n, channel_id,
                                        sequence & 0xFFFFFFFF, log_time, log_time))
        # bytes are kept as they are (immutable); anything else is copied now
        parts.append(data if type(data) is bytes else bytes(data))
        chunk.size = size = offset + _MESSAGE_HEAD_SIZE + n
        entries = chunk.index.get(channel_id)
        if entries is None:
            entries = chunk.index[channel_id] = []
        entries += (log_time, offset)
        if log_time > chunk.end:
            chunk.end = log_time
        elif log_time < chunk.start:
            chunk.start = log_time
        return size

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add a metadata record (after closing every open chunk)."""
        self.close_all()
        offset = self._out.tell()
        rb = RecordBuilder()
        Metadata(name=name, metadata=data).write(rb)
        self._out.write(rb.end())
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=rb.count, name=name))
        self._metadata_count += 1

    # --- chunks --------------------------------------------------------------------------
    def streams(self) -> list[str]:
        """The streams that have an open chunk with messages."""
        return [s for s, c in self._chunks.items() if c.parts]

    def close_chunk(self, stream: str) -> bool:
        """Write ``stream``'s open chunk and its message indexes, hand them to the OS; return
        whether there was one."""
        return self._write_chunks([stream]) == 1

    def close_all(self) -> int:
        """Close every open chunk; return how many were written.

        All of them go to the OS in one ``write``, compressed and framed first (the streams
        in the order they were opened: the recorder's main stream, which holds /clock,
        first), so that the window in which a killed process leaves one stream's chunk in
        the file and not the other's is the copy of the compressed bytes, not the
        compression too. A write to a regular file can still be cut short by SIGKILL (the
        kernel checks for it between pages): then the file ends with the main chunk and
        without the camera's, so the camera stream ends at most one chunk earlier (64
        frames at 1 MiB) than the others; ``scripts/bag repair`` reports it as missing.
        """
        return self._write_chunks(list(self._chunks))

    def _write_chunks(self, streams: list[str]) -> int:
        return self.write_detached(self.detach(streams))

    def detach(self, streams: list[str] | None = None) -> list[_OpenChunk]:
        """Take the open chunks of ``streams`` (default: every stream, in the order they
        were opened) out of the writer, so that the next messages start new chunks; write
        them with ``write_detached``. The two halves of ``close_all``, for a writer that
        compresses and writes in another thread (``ssm_bag.flush_thread``)."""
        taken = []
        for stream in list(self._chunks) if streams is None else streams:
            chunk = self._chunks.pop(stream, None)
            if chunk is not None and chunk.parts:
                taken.append(chunk)
        return taken

    def write_detached(self, chunks: list[_OpenChunk]) -> int:
        """Compress and frame ``chunks`` (from ``detach``), write them in one ``write`` and
        hand them to the OS; return how many were written. Only one thread may write."""
        return self.write_closed([
            ClosedChunk(c.start, c.end, c.size, c.parts,
                        [(cid, len(flat) // 2, message_index_record(cid, flat))
                         for cid, flat in c.index.items()]) for c in chunks])

    def write_closed(self, chunks: list[ClosedChunk]) -> int:
        """Compress and frame closed chunks, write them in one ``write`` and hand them to the
        OS; return how many were written. Only one thread may write. (``write_detached``
        for this writer's own chunks; the native recorder's come as ``ClosedChunk``.)"""
        pos = self._out.tell()
        blobs: list[bytes] = []
        done: list[tuple[ClosedChunk, ChunkIndex]] = []
        for chunk in chunks:
            blob, index = self._chunk_records(chunk, pos)
            blobs.append(blob)
            done.append((chunk, index))
            pos += len(blob)
        if not blobs:
            return 0
        self._out.write(blobs[0] if len(blobs) == 1 else b''.join(blobs))
        self._out.flush()
        counts = self._counts
        for chunk, index in done:
            self._chunk_indexes.append(index)
            for cid, n, _record in chunk.indexes:  # per chunk, not per message: the hot path
                counts[cid] += n
            if self._start_time is None or chunk.start < self._start_time:
                self._start_time = chunk.start
            self._end_time = max(self._end_time, chunk.end)
        return len(blobs)

    def _chunk_records(self, chunk: ClosedChunk, start: int) -> tuple[bytes, ChunkIndex]:
        """The Chunk record and its message indexes as written at file offset ``start``."""
        data, crc = self._encode(chunk.parts, chunk.size)
        rb = RecordBuilder()
        Chunk(message_start_time=chunk.start, message_end_time=chunk.end,
              uncompressed_size=chunk.size, uncompressed_crc=crc,
              compression=self._compression, data=data).write(rb)
        chunk_length = rb.count
        pieces = [rb.end()]
        offsets = {}
        total = chunk_length
        for cid, _n, record in chunk.indexes:
            offsets[cid] = start + total
            pieces.append(record)
            total += len(record)
        index = ChunkIndex(
            message_start_time=chunk.start, message_end_time=chunk.end,
            chunk_start_offset=start, chunk_length=chunk_length,
            message_index_offsets=offsets, message_index_length=total - chunk_length,
            compression=self._compression, compressed_size=len(data),
            uncompressed_size=chunk.size)
        return b''.join(pieces), index

    # --- end -----------------------------------------------------------------------------
    def finish(self) -> None:
        """Close the open chunks, write data end, summary, footer and magic."""
        self.close_all()
        rb = RecordBuilder()
        DataEnd(data_section_crc=0).write(rb)
        self._out.write(rb.end())
        summary_start = self._out.tell()
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: Opcode, records: list) -> None:
            begin = summary.count
            for r in records:
                r.write(summary)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                         group_length=summary.count - begin))

        group(Opcode.SCHEMA, list(self._schemas.values()))
        group(Opcode.CHANNEL, list(self._channels.values()))
        group(Opcode.STATISTICS, [Statistics(
            message_count=sum(self._counts.values()), schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=self._metadata_count, chunk_count=len(self._chunk_indexes),
            message_start_time=self._start_time or 0, message_end_time=self._end_time,
            channel_message_counts=dict(self._counts))])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + summary.count
        for o in offsets:
            o.write(summary)
        body = summary.end()
        crc = crc32(struct.pack('<BQQQ', Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                summary_offset_start), crc32(body))
        rb = RecordBuilder()
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
               summary_crc=crc).write(rb)
        self._out.write(body + rb.end() + MAGIC)
        self._out.flush()

    def _write_records(self, records: list) -> None:
        rb = RecordBuilder()
        for r in records:
            r.write(rb)
        self._out.write(rb.end())
        self._out.flush()  # definitions reach the disk before any chunk that needs them
