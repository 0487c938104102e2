"""Read ssm-sim bags (rosbag2 directories with one MCAP file) from your own scripts.

    import ssm_bag as bag            # the package re-exports this module's API and ssm_bag.arrays
    b = bag.open_bag('runs/x/bag')
    b.topics()                       # {'/ssm/vehicle/odom': 'nav_msgs/msg/Odometry', ...}
    b.counts()                       # {'/ssm/vehicle/odom': 20000, ...}
    for t_ns, msg in b.read('/ssm/controller/state'): ...
    od = bag.odometry(b)             # numpy arrays: od.t_ns, od.x, od.y, od.theta, ...
    log = bag.named_scalars(b, '/ssm/controller/log')   # {'t_ns': ..., 'steer_error': ...}
    mk = bag.markers(b)              # mk.t_ns, mk.front (N, 3), mk.rear (N, 3), NaN occluded

Reads go through the MCAP chunk and message indexes (``ssm_bag.index_read``): only the chunks
that hold the topic are read, and ``bag.raw(topic)`` gives a topic's bytes and log times as
numpy arrays, which ``ssm_bag.arrays`` decodes in bulk. ``read`` / ``messages`` deserialise
with rosbags (typestore ``Stores.ROS2_JAZZY``); times are the bag's log times, which the
recorder sets to the sim-time stamps [ns], in log-time order (ties in file order). A damaged bag (no
metadata.yaml, truncated or unindexed MCAP, undecodable record) raises a ``BagError``
subclass naming ``scripts/bag repair BAG``; an absent topic raises ``TopicNotFoundError``
listing the topics there are. Nothing here waits on anything: reads end or raise.
"""
from __future__ import annotations

import errno
import struct
from pathlib import Path
from typing import Any, Iterable, Iterator

import numpy as np
import yaml
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.summary import Summary

from ssm_bag.chunk_codec import crc32
from ssm_bag.index_read import ChunkError, IndexedFile, RawTopic
from ssm_bag.writer import deserialize, typestore
from ssm_bag.errors import (BagCorruptError, BagNotFoundError, BagTruncatedError,
                              MetadataInvalidError, MetadataMissingError, SummaryMissingError,
                              TopicNotFoundError, repair_hint)

#: PyYAML's safe loader, the libyaml one when built with it (same documents, 10x faster)
_YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)

MAGIC = b'\x89MCAP0\r\n'
FOOTER_LEN = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, crc
# MemoryError: a corrupt length field inside a chunk makes the mcap reader ask for gigabytes
_DECODE_ERRORS: tuple[type[BaseException], ...] = (McapError, struct.error, ValueError, EOFError,
                                                   IndexError, KeyError, MemoryError,
                                                   OverflowError)
try:  # a damaged zstd chunk fails in the decompressor, with its own exception type
    from zstandard import ZstdError
    _DECODE_ERRORS += (ZstdError,)
except ImportError:  # pragma: no cover - zstandard comes with mcap's extras
    pass


def bag_dir_of(path: Path | str) -> Path:
    """The bag directory meant by a command-line path: a run folder (``runs/x``, holding
    ``bag/`` and no .mcap file) means its ``bag/``; anything else is taken as given."""
    path = Path(path)
    if path.is_dir() and (path / 'bag').is_dir() and not any(path.glob('*.mcap')):
        return path / 'bag'
    return path


def find_mcap(bag_dir: Path) -> Path:
    """The single .mcap file of a bag directory.

    Raises:
        BagNotFoundError: ``bag_dir`` does not exist, or holds no (or several) .mcap files.
    """
    if not bag_dir.is_dir():
        raise BagNotFoundError(f'{bag_dir} is not a bag directory (no such directory)')
    files = sorted(p for p in bag_dir.iterdir() if p.suffix == '.mcap')
    if not files:
        hint = (f'; it looks like a run folder: its bag is {bag_dir / "bag"}'
                if (bag_dir / 'bag').is_dir() else '')
        if not hint and (bag_dir / 'run.json').is_file():
            hint = '; it is the folder of a run recorded with --no-record, which has no bag'
        elif not hint and (bag_dir.parent / 'run.json').is_file():
            hint = (f'; {bag_dir.parent} is the folder of a run that recorded nothing (--no-record, '
                    f'or it failed before recording)')
        raise BagNotFoundError(f'{bag_dir} holds no .mcap file; not a bag{hint}')
    if len(files) > 1:
        raise BagNotFoundError(f'{bag_dir} holds {len(files)} .mcap files '
                               f'({", ".join(p.name for p in files)}); ssm-sim bags have one')
    return files[0]


def check_mcap(mcap_path: Path, bag_dir: Path) -> Summary:
    """Verify magic, footer and summary of an MCAP file; return its summary.

    Raises:
        BagTruncatedError: start or end magic missing (file cut short).
        SummaryMissingError: valid footer but no summary section.
        BagCorruptError: the summary section fails its CRC, cannot be decoded, or lists a
            channel whose schema it lacks.
    """
    size = mcap_path.stat().st_size
    with mcap_path.open('rb') as f:
        head = f.read(len(MAGIC))
        if head != MAGIC:
            raise BagTruncatedError(f'{mcap_path} does not start with the MCAP magic '
                                    f'({size} bytes); {repair_hint(bag_dir)}')
        if size < 2 * len(MAGIC) + FOOTER_LEN:
            raise BagTruncatedError(f'{mcap_path} is cut short ({size} bytes, no footer); '
                                    f'{repair_hint(bag_dir)}')
        f.seek(-len(MAGIC), 2)
        if f.read() != MAGIC:
            raise BagTruncatedError(f'{mcap_path} has no end magic: the file is truncated '
                                    f'(recorder killed?); {repair_hint(bag_dir)}')
        f.seek(-(len(MAGIC) + FOOTER_LEN), 2)
        footer = f.read(FOOTER_LEN)
        if footer[0] != 0x02:
            raise BagCorruptError(f'{mcap_path} has no footer record; {repair_hint(bag_dir)}')
        summary_start = struct.unpack_from('<Q', footer, 9)[0]
        if summary_start == 0:
            raise SummaryMissingError(f'{mcap_path} has no summary (no index); '
                                      f'{repair_hint(bag_dir)}')
        if not len(MAGIC) < summary_start < size:
            raise BagCorruptError(f'{mcap_path}: summary offset {summary_start} is outside the '
                                  f'file; {repair_hint(bag_dir)}')
        summary_crc = struct.unpack_from('<I', footer, FOOTER_LEN - 4)[0]
        if summary_crc:  # 0: the writer computed none (MCAP spec); ours always does
            f.seek(summary_start)
            covered = f.read(size - len(MAGIC) - 4 - summary_start)
            if crc32(covered) != summary_crc:
                raise BagCorruptError(f'{mcap_path}: the summary section fails its CRC (index '
                                      f'damaged); {repair_hint(bag_dir)}')
        f.seek(0)  # the reader checks the magic where the file is positioned
        try:
            summary = SeekingReader(f).get_summary()
        except _DECODE_ERRORS as exc:
            raise BagCorruptError(f'{mcap_path}: summary unreadable ({exc}); '
                                  f'{repair_hint(bag_dir)}') from exc
    if summary is not None:
        orphans = sorted(ch.topic for ch in summary.channels.values()
                         if ch.schema_id not in summary.schemas)
        if orphans:  # only reachable in files written without a summary CRC
            raise BagCorruptError(f'{mcap_path}: the summary lists channels without a message '
                                  f'type ({", ".join(orphans)}); {repair_hint(bag_dir)}')
    if summary is None or summary.statistics is None:
        raise SummaryMissingError(f'{mcap_path} has no statistics in its summary; '
                                  f'{repair_hint(bag_dir)}')
    return summary


def read_metadata(bag_dir: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of ``bag_dir/metadata.yaml``.

    Checked for what ssm_tools uses: ``message_count`` an integer >= 0,
    ``topics_with_message_count`` a list, ``custom_data`` absent, empty or a mapping of
    scalars (returned with its values as strings).

    Raises:
        MetadataMissingError: no metadata.yaml. MetadataInvalidError: not UTF-8 YAML, or one
            of those fields is missing or malformed (the message names it).
    """
    path = bag_dir / 'metadata.yaml'
    if not path.exists():
        raise MetadataMissingError(f'{bag_dir} has no metadata.yaml (the recording was not '
                                   f'closed); {repair_hint(bag_dir)}')

    def invalid(why: str) -> MetadataInvalidError:
        return MetadataInvalidError(f'{path} is not rosbag2 metadata ({why}); '
                                    f'{repair_hint(bag_dir)}')

    try:
        # libyaml's parser when PyYAML has it: 50 ms less per bag than the pure-Python one
        doc = yaml.load(path.read_bytes().decode('utf-8'), Loader=_YAML_LOADER)
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise invalid(str(exc).replace('\n', ' ')) from exc
    info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise invalid('no rosbag2_bagfile_information mapping')
    count = info.get('message_count')
    if not isinstance(count, int) or isinstance(count, bool) or count < 0:
        raise invalid(f'message_count is {count!r}, not an integer >= 0')
    if not isinstance(info.get('topics_with_message_count'), list):
        raise invalid('topics_with_message_count is missing or not a list')
    custom = info.get('custom_data')
    if custom is not None:
        if not isinstance(custom, dict) or not all(
                isinstance(v, (str, int, float, bool)) for v in custom.values()):
            raise invalid(f'custom_data is {custom!r}, not a mapping of key: value pairs')
        info['custom_data'] = {str(k): str(v) for k, v in custom.items()}
    return info


class Bag:
    """An opened, verified bag. Use ``open_bag``; cached per topic after the first read."""

    def __init__(self, bag_dir: Path, mcap_path: Path, summary: Summary,
                 metadata: dict[str, Any]) -> None:
        self.path = bag_dir
        self.mcap_path = mcap_path
        self.summary = summary
        self.metadata = metadata
        self.custom_data: dict[str, str] = dict(metadata.get('custom_data') or {})
        self._types = {ch.topic: summary.schemas[ch.schema_id].name
                       for ch in summary.channels.values()}
        stats = summary.statistics
        assert stats is not None
        self._counts = {ch.topic: stats.channel_message_counts.get(cid, 0)
                        for cid, ch in summary.channels.items()}
        self._cids = {ch.topic: cid for cid, ch in summary.channels.items()}
        self._cache: dict[str, tuple[np.ndarray, list[Any]]] = {}
        self._raw: dict[str, RawTopic] = {}

    def __repr__(self) -> str:
        return f'Bag({str(self.path)!r}, {sum(self._counts.values())} messages)'

    def topics(self) -> dict[str, str]:
        """Topic name -> message type (``pkg/msg/Type``)."""
        return dict(self._types)

    def counts(self) -> dict[str, int]:
        """Topic name -> number of messages."""
        return dict(self._counts)

    def require(self, topic: str) -> None:
        """Raise TopicNotFoundError (listing the available topics) unless ``topic`` is here."""
        if topic not in self._types:
            raise TopicNotFoundError(f'topic {topic!r} is not in bag {self.path}; available: '
                                     f'{", ".join(sorted(self._types)) or "none"}')

    def _iter(self, topics: list[str]) -> Iterator[tuple[str, int, bytes]]:
        try:
            with self.mcap_path.open('rb') as f:
                reader = SeekingReader(f, validate_crcs=True)
                reader._summary = self.summary  # already read and verified by open_bag
                for _, channel, message in reader.iter_messages(topics=topics):
                    yield channel.topic, message.log_time, message.data
        except _DECODE_ERRORS as exc:
            raise BagCorruptError(f'{self.mcap_path}: a chunk cannot be decoded ({exc}); '
                                  f'{repair_hint(self.path)}') from exc
        except OSError as exc:
            if exc.errno != errno.EINVAL:
                raise  # a real I/O error, not damage to the file's contents
            # a corrupt index sends the reader to a negative file offset
            raise BagCorruptError(f'{self.mcap_path}: the index points outside the file; '
                                  f'{repair_hint(self.path)}') from exc

    def _decode(self, data: bytes, msgtype: str, topic: str) -> Any:
        try:
            return deserialize(data, msgtype)
        except ValueError as exc:
            raise BagCorruptError(f'{self.path}: a message of {topic} is not a valid {msgtype} '
                                  f'({exc}); repair cannot mend a malformed message: '
                                  f'Bag.read_raw({topic!r}) gives its bytes') from exc

    def verify(self) -> int:
        """Read every message (chunk CRCs checked); return how many there are.

        Raises:
            BagCorruptError: a topic's type is not a ROS 2 Jazzy standard message (ssm-sim
                records only those: the index is damaged), a chunk cannot be decoded, or
                fewer or more messages are readable than the summary counts.
        """
        known = typestore().fielddefs
        unknown = sorted(f'{t} ({ty})' for t, ty in self._types.items() if ty not in known)
        if unknown:
            raise BagCorruptError(f'{self.mcap_path}: topics whose type is not a ROS 2 Jazzy '
                                  f'standard message: {", ".join(unknown)}; '
                                  f'{repair_hint(self.path)}')
        n = sum(1 for _ in self._iter(list(self._types)))
        expected = sum(self._counts.values())
        if n != expected:
            raise BagCorruptError(f'{self.mcap_path}: {n} messages are readable but the summary '
                                  f'counts {expected}; {repair_hint(self.path)}')
        for topic in self._types:  # per topic the reader seeks through the message indexes
            got = sum(1 for _ in self._iter([topic]))
            if got != self._counts[topic]:
                raise BagCorruptError(f'{self.mcap_path}: {got} messages of {topic} are readable '
                                      f'but the summary counts {self._counts[topic]}; '
                                      f'{repair_hint(self.path)}')
        return n

    def _indexed(self, work):
        """Run ``work(IndexedFile)``, turning damage into ``BagCorruptError``."""
        try:
            with IndexedFile(self.mcap_path, self.summary) as f:
                return work(f)
        except ChunkError as exc:
            raise BagCorruptError(f'{self.mcap_path}: {exc}; {repair_hint(self.path)}') from exc
        except (ValueError, OverflowError) as exc:  # mmap of an emptied file, bad offsets
            raise BagCorruptError(f'{self.mcap_path}: the index does not fit the file ({exc}); '
                                  f'{repair_hint(self.path)}') from exc

    def raw(self, topic: str) -> RawTopic:
        """Every message of ``topic`` as arrays: log times [ns] and the serialized bytes
        (``ssm_bag.index_read.RawTopic``), in log-time order. Cached."""
        self.load_raw([topic])
        return self._raw[topic]

    def load_raw(self, topics: Iterable[str]) -> None:
        """Read several topics into the ``raw`` cache in one pass over their chunks."""
        want = [t for t in topics if t not in self._raw]
        for t in want:
            self.require(t)
        if want and not self.summary.chunk_indexes:  # messages outside chunks: not ours
            self._raw.update(self._unchunked(want))
        elif want:
            got = self._indexed(lambda f: f.read_many([self._cids[t] for t in want]))
            self._raw.update({t: got[self._cids[t]] for t in want})

    def _unchunked(self, topics: list[str]) -> dict[str, RawTopic]:
        """``raw`` of an MCAP file without chunks (another writer's), via the mcap reader."""
        got: dict[str, list[tuple[int, bytes]]] = {t: [] for t in topics}
        for topic, t, data in self._iter(topics):
            got[topic].append((t, data))
        out = {}
        for topic, items in got.items():
            sizes = np.array([len(d) for _, d in items], np.int64)
            starts = np.zeros(len(items), np.int64)
            np.cumsum(sizes[:-1], out=starts[1:])
            out[topic] = RawTopic(np.array([t for t, _ in items], np.int64),
                                  np.frombuffer(b''.join(d for _, d in items), np.uint8),
                                  starts, sizes)
        return out

    def read_raw(self, topic: str) -> Iterator[tuple[int, bytes]]:
        """Yield ``(t_ns, serialized CDR bytes)`` of ``topic`` in log-time order (one chunk
        in memory at a time)."""
        self.require(topic)
        if topic in self._raw or not self.summary.chunk_indexes:
            raw = self.raw(topic)
            for i, t in enumerate(raw.t_ns.tolist()):
                yield t, raw.message(i)
            return
        try:  # the file stays open while the caller iterates
            with IndexedFile(self.mcap_path, self.summary) as f:
                yield from f.iter_messages(self._cids[topic])
        except ChunkError as exc:
            raise BagCorruptError(f'{self.mcap_path}: {exc}; {repair_hint(self.path)}') from exc
        except (ValueError, OverflowError) as exc:
            raise BagCorruptError(f'{self.mcap_path}: the index does not fit the file ({exc}); '
                                  f'{repair_hint(self.path)}') from exc

    def read(self, topic: str) -> Iterator[tuple[int, Any]]:
        """Yield ``(t_ns, message)`` of ``topic``, deserialised with rosbags."""
        self.require(topic)
        if topic in self._cache:
            yield from zip(self._cache[topic][0].tolist(), self._cache[topic][1])
            return
        msgtype = self._types[topic]
        for t, data in self.read_raw(topic):
            yield t, self._decode(data, msgtype, topic)

    def preload(self, topics: Iterable[str]) -> None:
        """Deserialise several topics (rosbags, one message at a time) and keep them cached."""
        want = [t for t in topics if t not in self._cache]
        for t in want:
            self.require(t)
        for topic in want:
            raw = self.raw(topic)
            msgtype = self._types[topic]
            self._cache[topic] = (raw.t_ns, [self._decode(raw.message(i), msgtype, topic)
                                             for i in range(len(raw))])

    def messages(self, topic: str) -> tuple[np.ndarray, list[Any]]:
        """All of ``topic``: log times [ns] (int64 array) and messages (cached)."""
        self.preload([topic])
        return self._cache[topic]

    def log_times(self, topics: Iterable[str] | None = None) -> dict[str, np.ndarray]:
        """Log times [ns] of every message per topic, in log-time order, from the message
        indexes (no message is read)."""
        names = sorted(self._types) if topics is None else list(topics)
        for t in names:
            self.require(t)
        if not self.summary.chunk_indexes:
            return {t: self.raw(t).t_ns for t in names}
        return self._indexed(lambda f: {
            t: self._raw[t].t_ns if t in self._raw else f.log_times(self._cids[t])
            for t in names})


def open_bag(path: Path | str, *, require_metadata: bool = True) -> Bag:
    """Open and verify a bag directory (or the .mcap file inside one).

    Raises:
        BagNotFoundError, MetadataMissingError, MetadataInvalidError, BagTruncatedError,
        SummaryMissingError, BagCorruptError: all ``BagError``; the damaged-bag ones name
        the repair command.
    """
    path = Path(path)
    bag_dir = path.parent if path.suffix == '.mcap' and path.is_file() else path
    mcap_path = find_mcap(bag_dir)
    summary = check_mcap(mcap_path, bag_dir)
    metadata: dict[str, Any] = {}
    if require_metadata or (bag_dir / 'metadata.yaml').exists():
        metadata = read_metadata(bag_dir)
        stats = summary.statistics
        assert stats is not None
        if metadata['message_count'] != stats.message_count:
            raise MetadataInvalidError(
                f'{bag_dir}/metadata.yaml counts {metadata.get("message_count")} messages but '
                f'{mcap_path.name} holds {stats.message_count}; {repair_hint(bag_dir)}')
    return Bag(bag_dir, mcap_path, summary, metadata)

