"""Read chosen topics of an MCAP file in bulk, through its chunk and message indexes.

Why not ``mcap.reader.SeekingReader.iter_messages``: it breaks up every chunk that holds a
wanted topic into Python record objects and orders all messages through a heap, about
2 million comparisons for a 20 s bag; the analysis needs a few topics as arrays. Here:

* only the chunks whose chunk index lists a wanted channel are read (with ``ssm_bag.writer``'s
  layout the camera frames are in chunks of their own, so odometry readers skip them);
* the message index records after each chunk give every message's log time and offset as
  one ``numpy.frombuffer``; the payloads are cut out of the (decompressed, CRC-checked)
  chunk with numpy, as rows of a 2-D array when all messages of the topic have one size;
* log times alone (``log_times``) need no chunk at all, only the message indexes;
* the order is the one ``iter_messages`` gives: by log time, ties in file order (a stable
  sort of the file order), skipped when the file order is already sorted.

The message index is trusted only as far as it agrees with the chunk: every entry must point
at a message record of its channel with its log time, inside the chunk, and the counts must
add up to the summary's statistics; a chunk that fails is read record by record instead, so
a damaged index costs time, never messages. A chunk that cannot be decompressed or fails its
CRC raises ``ChunkError``. The message-index entries of the log times alone (``log_times``,
for the camera frames: no chunk is read) are checked against the chunk's time range and the
summary's counts (and the offsets against the chunk's size), and the chunks are read when
they do not fit; an entry damaged into other plausible values would go unseen there (MCAP
gives message indexes no CRC), never in the messages themselves.
"""
from __future__ import annotations

import mmap
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.summary import Summary

from ssm_bag.chunk_codec import crc32

_MESSAGE_OPCODE = 0x05
_INDEX_OPCODE = 0x07
_PAYLOAD_AT = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, log and publish time
_INDEX_HEAD = struct.Struct('<BQHI')   # opcode, record length, channel id, array byte length
_CHUNK_HEAD = struct.Struct('<BQQQQII')  # opcode, length, start, end, size, crc, compression
#: the head of a message record up to its payload, as one packed numpy record
_MESSAGE_HEAD = np.dtype([('op', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                          ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8')])
assert _MESSAGE_HEAD.itemsize == _PAYLOAD_AT
#: records of chunks read together by ``IndexedFile.read_many`` [B]
_GROUP_BYTES = 16 << 20


class ChunkError(ValueError):
    """A chunk cannot be read: cut short, not decompressible, or it fails its CRC."""


@dataclass
class RawTopic:
    """Every message of one topic: log times [ns] and payloads, in log-time order.

    Attributes:
        t_ns: int64 log times (sorted; ties in file order).
        payload: uint8 buffer holding the serialized messages.
        starts, lengths: int64 offset into ``payload`` and size [B] of message i.
    """

    t_ns: np.ndarray
    payload: np.ndarray
    starts: np.ndarray
    lengths: np.ndarray

    def __len__(self) -> int:
        return len(self.t_ns)

    def message(self, i: int) -> bytes:
        """The serialized bytes of message ``i``."""
        s = int(self.starts[i])
        return self.payload[s:s + int(self.lengths[i])].tobytes()

    def rows(self) -> np.ndarray | None:
        """(N, size) uint8 array of the messages when all have one size, else None."""
        n = len(self.t_ns)
        if n == 0:
            return np.zeros((0, 0), np.uint8)
        size = int(self.lengths[0])
        if not np.all(self.lengths == size):
            return None
        if np.array_equal(self.starts, np.arange(n, dtype=np.int64) * size):
            return self.payload[:n * size].reshape(n, size)
        return self.payload[self.starts[:, None] + np.arange(size)]


class IndexedFile:
    """An MCAP file opened for bulk reads (memory-mapped). Use as a context manager."""

    def __init__(self, path: Path, summary: Summary) -> None:
        self.path = Path(path)
        self.summary = summary
        self._file = self.path.open('rb')
        self._map = mmap.mmap(self._file.fileno(), 0, access=mmap.ACCESS_READ)
        self._bytes = np.frombuffer(self._map, np.uint8)
        self._chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
        stats = summary.statistics
        self._expected = dict(stats.channel_message_counts) if stats else {}

    def close(self) -> None:
        """Release the file, and the mapping unless arrays still view it.

        The index entries, and the records of an uncompressed chunk, are views of the mapping
        (no copy). One may outlive the reading: a caller's array, or a frame held by another
        thread, as Dask's sampling profiler holds a worker's frames (``BufferError: cannot
        close exported pointers exist`` ended a sweep point under load). Then the mapping is
        unmapped when the last view is freed, and the views stay valid until then.
        """
        del self._bytes
        try:
            self._map.close()
        except BufferError:
            pass  # unmapped with the last view (mmap's own deallocation)
        self._file.close()

    def __enter__(self) -> 'IndexedFile':
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- indexes -------------------------------------------------------------------------
    def _index_entries(self, chunk, cid: int) -> np.ndarray | None:
        """(n, 2) uint64 (log time, offset in the chunk's records) of ``cid``, or None when
        the message index record is missing or malformed."""
        at = chunk.message_index_offsets.get(cid)
        if at is None or at + _INDEX_HEAD.size > len(self._map):
            return None
        op, length, channel, nbytes = _INDEX_HEAD.unpack_from(self._map, at)
        if op != _INDEX_OPCODE or channel != cid or nbytes % 16 or length != 2 + 4 + nbytes \
                or at + _INDEX_HEAD.size + nbytes > len(self._map):
            return None
        return np.frombuffer(self._map, '<u8', nbytes // 8,
                             at + _INDEX_HEAD.size).reshape(-1, 2)

    def log_times(self, cid: int) -> np.ndarray:
        """Log times [ns] of channel ``cid`` in log-time order, from the message indexes only
        (the chunks are read only when an index does not add up)."""
        parts = []
        for chunk in self._chunks:
            if cid not in chunk.message_index_offsets:
                continue
            entries = self._index_entries(chunk, cid)
            if entries is None or (len(entries) and (
                    entries[:, 0].min() < chunk.message_start_time or
                    entries[:, 0].max() > chunk.message_end_time or
                    entries[:, 1].max() + _PAYLOAD_AT > chunk.uncompressed_size)):
                return self.read(cid).t_ns
            parts.append(entries[np.argsort(entries[:, 1], kind='stable'), 0])
        t = np.concatenate(parts).astype(np.int64) if parts else np.zeros(0, np.int64)
        if len(t) != self._expected.get(cid, 0):
            return self.read(cid).t_ns
        return _sorted(t)

    # --- messages ------------------------------------------------------------------------
    def records(self, chunk) -> np.ndarray:
        """The (decompressed, CRC-checked) records of a chunk as a uint8 array."""
        at = chunk.chunk_start_offset
        if at + _CHUNK_HEAD.size > len(self._map):
            raise ChunkError(f'chunk at {at} lies outside the file')
        op, _, _, _, size, crc, clen = _CHUNK_HEAD.unpack_from(self._map, at)
        pos = at + _CHUNK_HEAD.size
        compression = bytes(self._map[pos:pos + clen]).decode('ascii', 'replace')
        pos += clen
        if op != 0x06 or pos + 8 > len(self._map):
            raise ChunkError(f'no chunk record at {at}')
        (rlen,) = struct.unpack_from('<Q', self._map, pos)
        pos += 8
        if pos + rlen > len(self._map):
            raise ChunkError(f'chunk at {at} is cut short')
        raw = memoryview(self._map)[pos:pos + rlen]
        try:
            if compression == 'zstd':
                import zstandard
                raw = zstandard.ZstdDecompressor().decompress(raw, max_output_size=size)
            elif compression == 'lz4':
                import lz4.frame
                raw = lz4.frame.decompress(raw)
            elif compression:
                raise ChunkError(f'chunk at {at}: unknown compression {compression!r}')
        except ChunkError:
            raise
        except Exception as exc:  # zstandard.ZstdError, RuntimeError of lz4
            raise ChunkError(f'chunk at {at} cannot be decompressed ({exc})') from exc
        if len(raw) != size:
            raise ChunkError(f'chunk at {at} holds {len(raw)} bytes, its header says {size}')
        if crc and crc32(raw) != crc:
            raise ChunkError(f'chunk at {at} fails its CRC')
        return np.frombuffer(raw, np.uint8)

    def _from_index(self, rec: np.ndarray, entries: np.ndarray, cid: int, base=0, end=None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(times, payload starts, lengths) of ``entries`` checked against the records.

        ``rec`` may hold several chunks one after another: then ``base`` and ``end`` give,
        per entry, where its chunk's records start and end in ``rec`` (its offsets are
        relative to ``base``), and every message must lie inside its own chunk."""
        off = entries[:, 1].astype(np.int64)
        if len(off) == 0:
            return off, off, off
        end = len(rec) if end is None else end
        if off.min() < 0 or np.any(off + base + _PAYLOAD_AT > end):
            return None
        off = off + base
        head = _rows(rec, off, _PAYLOAD_AT).view(_MESSAGE_HEAD)[:, 0]
        t = head['log_time']
        size = head['length'].astype(np.int64) - (_PAYLOAD_AT - 9)
        if not (np.all((head['op'] == _MESSAGE_OPCODE) & (head['channel'] == cid) &
                       (t == entries[:, 0]) & (size >= 0)) and
                np.all(off + _PAYLOAD_AT + size <= end)):
            return None
        return t.astype(np.int64), off + _PAYLOAD_AT, size

    @staticmethod
    def _from_records(rec: np.ndarray, cid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The same, by walking the chunk's records one by one (a damaged message index)."""
        data = rec.tobytes()
        times, starts, sizes = [], [], []
        pos, n = 0, len(data)
        while pos + 9 <= n:
            op, length = data[pos], struct.unpack_from('<Q', data, pos + 1)[0]
            end = pos + 9 + length
            if end > n:
                raise ChunkError(f'a record at {pos} of the chunk runs past its end')
            if op == _MESSAGE_OPCODE:
                if length < _PAYLOAD_AT - 9:
                    raise ChunkError(f'a message record at {pos} of the chunk is too short')
                channel, = struct.unpack_from('<H', data, pos + 9)
                if channel == cid:
                    times.append(struct.unpack_from('<Q', data, pos + 15)[0])
                    starts.append(pos + _PAYLOAD_AT)
                    sizes.append(end - pos - _PAYLOAD_AT)
            pos = end
        return (np.array(times, np.int64), np.array(starts, np.int64),
                np.array(sizes, np.int64))

    def read(self, cid: int, *, walk: bool = False) -> RawTopic:
        """Every message of channel ``cid`` (see ``RawTopic``); ``walk``: ignore the message
        indexes and walk every chunk's records (done by itself when the counts of the
        indexes do not add up to the summary's).

        Raises:
            ChunkError: a chunk holding the channel cannot be read.
        """
        return self.read_many([cid], walk=walk)[cid]

    def read_many(self, cids: list[int], *, walk: bool = False) -> dict[int, RawTopic]:
        """``read`` of several channels, each chunk decompressed once.

        The chunks are taken in groups of about ``_GROUP_BYTES`` of records, checked and cut
        with one set of array operations per channel and group (one per chunk cost ~80 us
        of numpy overhead each, 0.2 CPU s for a 20 s bag); a group that fails a check is
        done again chunk by chunk, so a damaged index still costs one chunk's walk."""
        parts: dict[int, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {c: [] for c in cids}
        group: list[tuple[object, list[int], np.ndarray]] = []
        held = 0
        for chunk in self._chunks:
            here = [c for c in cids if c in chunk.message_index_offsets]
            if not here:
                continue
            group.append((chunk, here, self.records(chunk)))
            held += len(group[-1][2])
            if held >= _GROUP_BYTES:
                self._read_group(group, cids, parts, walk)
                group, held = [], 0
        self._read_group(group, cids, parts, walk)
        out = {}
        for cid, got in parts.items():
            if not walk and sum(len(t) for t, _, _ in got) != self._expected.get(cid, 0):
                out[cid] = self.read(cid, walk=True)
            else:
                out[cid] = _assemble(got)
        return out

    def _read_group(self, group: list, cids: list[int], parts: dict, walk: bool) -> None:
        """Append each channel's (times, sizes, payloads) of a group of chunks to ``parts``."""
        if not group:
            return
        if walk or len(group) == 1:
            for chunk, here, rec in group:
                for cid in here:
                    parts[cid].append(self._one_chunk(chunk, rec, cid, walk))
            return
        rec = np.concatenate([r for _, _, r in group])
        starts = np.cumsum([0] + [len(r) for _, _, r in group])
        for cid in cids:
            members = [k for k, (_, here, _) in enumerate(group) if cid in here]
            if not members:
                continue
            indexes = [self._index_entries(group[k][0], cid) for k in members]
            got = None
            if all(e is not None for e in indexes):
                entries = np.concatenate([e[np.argsort(e[:, 1], kind='stable')] for e in indexes])
                n = [len(e) for e in indexes]
                got = self._from_index(rec, entries, cid, np.repeat(starts[members], n),
                                       np.repeat(starts[[k + 1 for k in members]], n))
            if got is None:
                for k in members:
                    chunk, _, one = group[k]
                    parts[cid].append(self._one_chunk(chunk, one, cid, walk))
                continue
            t, start, size = got
            parts[cid].append((t, size, _gather(rec, start, size)))

    def _one_chunk(self, chunk, rec: np.ndarray, cid: int, walk: bool
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, sizes, payloads) of ``cid`` in one chunk: by its message index when that
        agrees with the records, else by walking them."""
        entries = None if walk else self._index_entries(chunk, cid)
        got = None if entries is None else self._from_index(
            rec, entries[np.argsort(entries[:, 1], kind='stable')], cid)
        if got is None:
            got = self._from_records(rec, cid)
        t, start, size = got
        return t, size, _gather(rec, start, size)

    def iter_messages(self, cid: int):
        """Yield ``(t_ns, bytes)`` of channel ``cid`` in log-time order, one chunk in memory at
        a time when the chunks follow each other in time (else all at once, sorted)."""
        last = None
        plan = []
        for chunk in self._chunks:
            if cid not in chunk.message_index_offsets:
                continue
            entries = self._index_entries(chunk, cid)
            if entries is None or len(entries) == 0:
                plan = None
                break
            t = entries[np.argsort(entries[:, 1], kind='stable'), 0]
            if np.any(t[1:] < t[:-1]) or (last is not None and t[0] < last):
                plan = None
                break
            last = int(t[-1])
            plan.append(chunk)
        if plan is None or sum(self._count_in(c, cid) for c in plan) != self._expected.get(cid, 0):
            topic = self.read(cid)
            for i, t in enumerate(topic.t_ns.tolist()):
                yield t, topic.message(i)
            return
        for chunk in plan:
            rec = self.records(chunk)
            entries = self._index_entries(chunk, cid)
            got = self._from_index(rec, entries[np.argsort(entries[:, 1], kind='stable')], cid)
            if got is None:
                got = self._from_records(rec, cid)
            t, start, size = got
            data = rec.tobytes() if len(start) > 64 else None
            for ti, s, n in zip(t.tolist(), start.tolist(), size.tolist()):
                yield ti, data[s:s + n] if data is not None else rec[s:s + n].tobytes()

    def _count_in(self, chunk, cid: int) -> int:
        entries = self._index_entries(chunk, cid)
        return 0 if entries is None else len(entries)


def _assemble(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> RawTopic:
    """One ``RawTopic`` from per-chunk (times, sizes, payloads), sorted by log time."""
    if not parts:
        empty = np.zeros(0, np.int64)
        return RawTopic(empty, np.zeros(0, np.uint8), empty, empty)
    t = np.concatenate([p[0] for p in parts])
    size = np.concatenate([p[1] for p in parts])
    payload = np.concatenate([p[2] for p in parts]) if len(parts) > 1 else parts[0][2]
    starts = np.zeros(len(size), np.int64)
    np.cumsum(size[:-1], out=starts[1:])
    if len(t) > 1 and np.any(t[1:] < t[:-1]):
        order = np.argsort(t, kind='stable')
        t, starts, size = t[order], starts[order], size[order]
    return RawTopic(t, payload, starts, size)


def _rows(rec: np.ndarray, start: np.ndarray, size: int) -> np.ndarray:
    """(n, size) copy of ``rec[start[i]:start[i] + size]`` (every row inside ``rec``): rows
    taken from a sliding-window view, so the copy costs n x size bytes and no index array
    of that many entries."""
    if size == 0:
        return np.zeros((len(start), 0), np.uint8)
    return np.lib.stride_tricks.sliding_window_view(rec, size)[start]


def _gather(rec: np.ndarray, start: np.ndarray, size: np.ndarray) -> np.ndarray:
    """The payloads ``rec[start[i]:start[i] + size[i]]`` one after another (a copy)."""
    if len(start) == 0:
        return np.zeros(0, np.uint8)
    if np.all(size == size[0]):
        return _rows(rec, start, int(size[0])).reshape(-1)
    return np.concatenate([rec[s:s + n] for s, n in zip(start.tolist(), size.tolist())])


def _sorted(t: np.ndarray) -> np.ndarray:
    if len(t) > 1 and np.any(t[1:] < t[:-1]):
        return np.sort(t, kind='stable')
    return t
