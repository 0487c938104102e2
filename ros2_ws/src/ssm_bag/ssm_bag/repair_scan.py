"""Read what is readable of a damaged MCAP file, skipping damaged stretches (for ``repair``).

Records are read in order with the mcap ``StreamReader``. At a record that is cut short or
fails its CRC, the scan does not stop: it searches forward for the next chunk that is whole
and passes its CRC, and reads on from there. So a stretch overwritten in the middle of a
file (a bad sector, a stray write) costs the messages of the chunks it touched, not all
that follows; a file cut short loses its tail as before. Schemas and channels whose
defining chunk was damaged are taken from the summary section when it is readable.
"""
from __future__ import annotations

import io
import mmap
import struct
from dataclasses import dataclass, field
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from ssm_bag.errors import RepairError

_READ_ERRORS = (Exception,)  # any decoding failure marks a damaged record
_CHUNK_OPCODE = 0x06
#: chunk content before its records: start and end time, uncompressed size, CRC, the
#: compression string's length prefix, and the records' length
_CHUNK_FIXED = 8 + 8 + 8 + 4 + 4 + 8
_COMPRESSIONS = (b'', b'zstd', b'lz4')
#: the record opcodes of MCAP v0 (header 0x01 ... data end 0x0f)
_OPCODES = frozenset(int(op) for op in Opcode)


@dataclass
class Scan:
    """What a scan recovered, and which byte ranges [start, end) it could not read."""

    size: int
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    skipped: list[tuple[int, int]] = field(default_factory=list)  # damaged, mid-file [B]
    end: int = 0  # where reading stopped: the unreadable tail is [end, size) [B]

    @property
    def skipped_bytes(self) -> int:
        return sum(b - a for a, b in self.skipped)


def _whole_chunk_at(data: mmap.mmap, at: int, size: int) -> bool:
    """Whether a chunk record that is complete and passes its CRC starts at ``at``."""
    if at + 9 + _CHUNK_FIXED > size or data[at] != _CHUNK_OPCODE:
        return False
    length = struct.unpack_from('<Q', data, at + 1)[0]
    if length < _CHUNK_FIXED or at + 9 + length > size:
        return False
    base = at + 9
    crc = struct.unpack_from('<I', data, base + 24)[0]
    comp_len = struct.unpack_from('<I', data, base + 28)[0]
    if comp_len > 8 or bytes(data[base + 32:base + 32 + comp_len]) not in _COMPRESSIONS:
        return False
    records_len = struct.unpack_from('<Q', data, base + 32 + comp_len)[0]
    if records_len != length - _CHUNK_FIXED - comp_len or crc == 0:
        return False  # without a CRC a chunk found by searching cannot be trusted
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(data[base:base + length])))
        breakup_chunk(chunk, validate_crc=True)
    except _READ_ERRORS:
        return False
    return True


def _next_whole_chunk(data: mmap.mmap, start: int, size: int) -> int | None:
    """Offset of the first whole, CRC-checked chunk at or after ``start``, or None."""
    at = data.find(bytes([_CHUNK_OPCODE]), start)
    while at != -1:
        if _whole_chunk_at(data, at, size):
            return at
        at = data.find(bytes([_CHUNK_OPCODE]), at + 1)
    return None


def _keep(scan: Scan, records) -> None:
    for r in records:
        if isinstance(r, Schema):
            scan.schemas[r.id] = r
        elif isinstance(r, Channel):
            scan.channels[r.id] = r
        elif isinstance(r, Message):
            scan.messages.append(r)


def _summary_definitions(mcap_path: Path, scan: Scan) -> None:
    """Fill in schemas and channels the data section lost, from a readable summary."""
    from mcap.reader import SeekingReader
    try:
        with mcap_path.open('rb') as f:
            summary = SeekingReader(f).get_summary()
    except _READ_ERRORS:
        return
    if summary is None:
        return
    for sid, schema in summary.schemas.items():
        scan.schemas.setdefault(sid, schema)
    for cid, channel in summary.channels.items():
        scan.channels.setdefault(cid, channel)


def scan(mcap_path: Path) -> Scan:
    """Read every readable record of ``mcap_path`` (see the module docstring).

    Raises:
        RepairError: not even the MCAP header is readable.
    """
    size = mcap_path.stat().st_size
    out = Scan(size)
    with mcap_path.open('rb') as f:
        reader = StreamReader(f, emit_chunks=True, validate_crcs=False, record_size_limit=size)
        records = reader.records  # one generator: each access of .records makes a new one
        try:
            next(records)
        except _READ_ERRORS as exc:
            raise RepairError(f'{mcap_path} has no readable MCAP header ({exc}); nothing '
                              'can be recovered') from exc
        base, good = 0, reader._stream.count  # noqa: SLF001 (bytes consumed so far)
        data = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) if size else None
        try:
            while True:
                try:
                    if data is not None and good < size and data[good] not in _OPCODES:
                        # the reader would skip an unknown opcode in silence (as the spec
                        # says): here it is damage, e.g. zeros over a chunk's header
                        raise ValueError(f'opcode {data[good]:#04x} at {good}')
                    rec = next(records)
                    inner = breakup_chunk(rec, validate_crc=True) if isinstance(rec, Chunk) \
                        else [rec]
                except StopIteration:
                    break
                except _READ_ERRORS:
                    resume = _next_whole_chunk(data, good + 1, size) if data else None
                    if resume is None:
                        break  # nothing whole after it: the rest is the lost tail
                    out.skipped.append((good, resume))
                    f.seek(resume)
                    reader = StreamReader(f, skip_magic=True, emit_chunks=True,
                                          validate_crcs=False, record_size_limit=size)
                    records, base, good = reader.records, resume, resume
                    continue
                _keep(out, inner)
                good = base + reader._stream.count  # noqa: SLF001
                if isinstance(rec, (DataEnd, Footer)):
                    good = size  # every message is read; what follows is the index, rebuilt
                    break
        finally:
            if data is not None:
                data.close()
    out.end = good
    if out.skipped:
        _summary_definitions(mcap_path, out)
    return out
