"""Bulk reads (issue 17): chunk streams, compression, index reads and bulk CDR decoding.

Oracles: rosbags' per-message deserialiser (independent of ``ssm_bag.bulk_cdr``), the mcap
library's own reader for the messages in the file, and the synthetic bag's known content.
"""
from __future__ import annotations

import struct

import numpy as np
import pytest
from mcap.reader import SeekingReader
from rosbags.typesys import Stores, get_typestore

import ssm_bag as bag
from ssm_bag.writer import BagWriter
from ssm_common.raw_cdr import ImageWriter, JointStateWriter
from ssm_common.topics import TOPICS, spec_for
from bag_synth import Synth, messages_in, write_synth_bag

ODOM, JOINTS, TYRE = '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state'
IMAGE = '/ssm/camera/image_raw'


@pytest.fixture(scope='module', params=['none', 'zstd', 'lz4'])
def synth(request, tmp_path_factory):
    d = tmp_path_factory.mktemp(f'bulk_{request.param}') / 'bag'
    write_synth_bag(d, Synth(steps=600, drop_odom=(100,)), max_chunk_bytes=8192,
                    compression=request.param)
    return d


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


def test_bulk_arrays_equal_rosbags_message_by_message(synth):
    b = bag.open_bag(synth)
    ts = get_typestore(Stores.ROS2_JAZZY)
    od = bag.odometry(b)
    msgs = [(t, ts.deserialize_cdr(d, 'nav_msgs/msg/Odometry')) for t, d in b.read_raw(ODOM)]
    assert od.t_ns.tolist() == [t for t, _ in msgs] and len(msgs) == 599
    assert _bits(od.x) == _bits([m.pose.pose.position.x for _, m in msgs])
    assert _bits(od.omega) == _bits([m.twist.twist.angular.z for _, m in msgs])
    tyre = bag.named_scalars(b, TYRE)
    first = ts.deserialize_cdr(next(b.read_raw(TYRE))[1], 'sensor_msgs/msg/JointState')
    assert list(tyre)[1:] == list(first.name)
    assert tyre['friction_case'][0] == first.position[list(first.name).index('friction_case')]
    js = bag.joint_states(b)
    assert set(js.effort) == {'camera_arm', 'rear_steer'}
    assert all(np.isnan(v).all() for v in js.effort.values())  # empty effort[]: NaN, as before
    mk = bag.markers(b)
    occluded = ~np.isfinite(mk.rear).all(axis=1)
    assert occluded.any() and np.isnan(mk.rear[occluded]).all()


def test_reads_equal_the_mcap_library_and_counts_come_from_the_index(synth):
    b = bag.open_bag(synth)
    for topic, msgs in messages_in(synth).items():
        assert list(b.read_raw(topic)) == msgs, topic
        raw = b.raw(topic)
        assert [raw.message(i) for i in range(len(raw))] == [m for _, m in msgs]
        assert b.log_times([topic])[topic].tolist() == [t for t, _ in msgs]


def test_a_topic_whose_layout_changes_is_decoded_message_by_message(tmp_path):
    d = tmp_path / 'bag'
    with BagWriter(d) as w:
        rec = w.add_topic(TOPICS[TYRE])
        for k, names in enumerate([('a', 'b'), ('a', 'b'), ('b', 'c', 'a')]):
            w.write(rec, k * 1_000_000,
                    JointStateWriter(names).pack(k * 1_000_000, [1.0 + k] * len(names)))
    cols = bag.named_scalars(bag.open_bag(d), TYRE)
    assert list(cols) == ['t_ns', 'a', 'b', 'c']
    assert cols['a'].tolist() == [1.0, 2.0, 3.0] and cols['b'].tolist() == [1.0, 2.0, 3.0]
    assert np.isnan(cols['c'][:2]).all() and cols['c'][2] == 3.0


def test_camera_frames_have_chunks_of_their_own(tmp_path):
    d = tmp_path / 'bag'
    image = ImageWriter('camera_optical', 16, 16, 'mono8')
    from ssm_common.odom_cdr import OdomWriter
    odom = OdomWriter('course', 'base_link')
    with BagWriter(d, max_chunk_bytes=4096, compression='zstd') as w:
        ri, ro = w.add_topic(TOPICS[IMAGE]), w.add_topic(TOPICS[ODOM])
        for k in range(300):
            t = k * 1_000_000
            w.write(ri, t, image.pack(t, bytes([k % 256]) * 256))
            w.write(ro, t, odom.pack(t, k * 1e-3, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0))
    with open(d / 'bag_0.mcap', 'rb') as f:
        summary = SeekingReader(f).get_summary()
    cids = {ch.topic: cid for cid, ch in summary.channels.items()}
    holding = [set(c.message_index_offsets) for c in summary.chunk_indexes]
    assert {cids[IMAGE]} in holding and {cids[ODOM]} in holding
    assert not any({cids[IMAGE], cids[ODOM]} <= h for h in holding)
    b = bag.open_bag(d)
    assert bag.odometry(b).x.tolist() == [k * 1e-3 for k in range(300)]
    assert [t for t, _ in b.read_raw(IMAGE)] == [k * 1_000_000 for k in range(300)]


def _copy_for_damage(synth, tmp_path):
    """A copy of the synthetic bag to damage: (bag dir, mcap path, its bytes, its MCAP
    summary, the odometry channel id)."""
    import shutil
    d = tmp_path / 'bag'
    shutil.copytree(synth, d)
    path = d / 'bag_0.mcap'
    data = bytearray(path.read_bytes())
    with open(path, 'rb') as f:
        summary = SeekingReader(f).get_summary()
    cid = next(c for c, ch in summary.channels.items() if ch.topic == ODOM)
    return d, path, data, summary, cid


def test_a_damaged_message_index_costs_no_message(synth, tmp_path):
    """Message indexes lie outside the chunks' CRC: a reader must not trust them blindly."""
    d, path, data, summary, cid = _copy_for_damage(synth, tmp_path)
    chunk = next(c for c in summary.chunk_indexes if cid in c.message_index_offsets)
    at = chunk.message_index_offsets[cid] + 1 + 8 + 2 + 4  # the first (time, offset) entry
    original = messages_in(synth)[ODOM]
    struct.pack_into('<QQ', data, at, 5, 3)  # plausible, but the middle of a record
    path.write_bytes(bytes(data))
    b = bag.open_bag(d)
    assert list(b.read_raw(ODOM)) == original
    assert bag.odometry(b).t_ns.tolist() == [t for t, _ in original]
    struct.pack_into('<QQ', data, at, 5, 1 << 40)  # past the chunk's end
    path.write_bytes(bytes(data))
    b = bag.open_bag(d)
    assert b.log_times([ODOM])[ODOM].tolist() == [t for t, _ in original]
    assert list(b.read_raw(ODOM)) == original


def test_unknown_compression_is_refused(tmp_path):
    from ssm_bag.errors import BagWriteError
    with pytest.raises(BagWriteError, match='not one of none, zstd, lz4'):
        BagWriter(tmp_path / 'b', compression='bz2')
    assert spec_for(ODOM, None).msgtype == 'nav_msgs/msg/Odometry'


def test_an_unchunked_mcap_of_another_writer_is_read_through_the_mcap_library(tmp_path):
    from mcap.writer import Writer
    from ssm_bag.writer import typestore
    from ssm_common.raw_cdr import ClockWriter
    d = tmp_path / 'bag'
    d.mkdir()
    clock = ClockWriter()
    with open(d / 'bag_0.mcap', 'wb') as f:
        w = Writer(f, use_chunking=False)
        w.start(profile='ros2')
        text, _ = typestore().generate_msgdef('rosgraph_msgs/msg/Clock', ros_version=2)
        cid = w.register_channel('/clock', 'cdr', w.register_schema(
            'rosgraph_msgs/msg/Clock', 'ros2msg', text.encode()))
        for k in (2, 0, 1):  # out of order in the file: read in log-time order
            w.add_message(cid, k * 1_000_000, clock.pack(k * 1_000_000), k * 1_000_000)
        w.finish()
    b = bag.open_bag(d, require_metadata=False)
    assert [t for t, _ in b.read_raw('/clock')] == [0, 1_000_000, 2_000_000]
    assert b.log_times(['/clock'])['/clock'].tolist() == [0, 1_000_000, 2_000_000]
    assert b.raw('/clock').message(0) == clock.pack(0)


def test_an_index_entry_pointing_into_the_next_chunk_is_not_taken(synth, tmp_path):
    """read_many cuts several chunks' records out of one buffer: an offset past its own chunk
    that lands exactly on the next chunk's first odometry record, with that record's log
    time, must not be taken for it."""
    d, path, data, summary, cid = _copy_for_damage(synth, tmp_path)
    holding = sorted((c for c in summary.chunk_indexes if cid in c.message_index_offsets),
                     key=lambda c: c.chunk_start_offset)
    assert len(holding) > 2  # one read_many group holds several chunks of odometry
    first, second = holding[:2]

    def entries(chunk):
        at = chunk.message_index_offsets[cid] + 1 + 8 + 2 + 4
        n = struct.unpack_from('<I', data, at - 4)[0] // 16
        return at, sorted(struct.iter_unpack('<QQ', bytes(data[at:at + 16 * n])),
                          key=lambda e: e[1])
    at, _ = entries(first)
    t_next, off_next = entries(second)[1][0]
    struct.pack_into('<QQ', data, at, t_next, first.uncompressed_size + off_next)
    path.write_bytes(bytes(data))
    original = messages_in(synth)[ODOM]
    b = bag.open_bag(d)
    assert list(b.read_raw(ODOM)) == original
    assert bag.odometry(b).t_ns.tolist() == [t for t, _ in original]


def test_closing_while_a_view_of_the_mapping_lives_keeps_the_view_valid(synth):
    """A view of the mapped file that outlives the reading (a caller's array, a frame that
    another thread such as Dask's profiler holds) does not make ``close`` raise
    ``BufferError``; the view still reads the file's bytes."""
    from ssm_bag.index_read import IndexedFile
    b = bag.open_bag(synth)
    cid = next(c for c, ch in b.summary.channels.items() if ch.topic == ODOM)
    f = IndexedFile(b.mcap_path, b.summary)
    chunk = next(c for c in f._chunks if cid in c.message_index_offsets)
    entries = f._index_entries(chunk, cid)  # a view of the mapping, not a copy
    assert entries is not None and entries.base is not None
    expected = entries.copy()
    records = f.records(chunk)
    f.close()  # raised BufferError: cannot close exported pointers exist
    assert np.array_equal(entries, expected) and len(records) == chunk.uncompressed_size
    assert f._file.closed
