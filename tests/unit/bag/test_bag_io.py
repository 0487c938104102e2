"""Writer/reader round trip, rosbag2 metadata, embedded definitions, CDR stamps."""
from __future__ import annotations

import random

import numpy as np
import pytest
import yaml
from rclpy.serialization import serialize_message

import ssm_bag as bag
from ssm_bag.writer import BagWriter
from ssm_common.raw_cdr import clock_ns as stamp_ns
from ssm_bag.errors import (BagNotFoundError, BagWriteError, MetadataMissingError,
                              TopicNotFoundError)
from ssm_common.topics import TOPICS
from bag_synth import Synth, messages_in, write_synth_bag


@pytest.fixture(scope='module')
def small_bag(tmp_path_factory):
    d = tmp_path_factory.mktemp('io') / 'bag'
    syn = write_synth_bag(d, Synth(steps=400, drop_odom=(100,)))
    return d, syn


def test_round_trip_counts_and_contents(small_bag):
    d, syn = small_bag
    b = bag.open_bag(d)
    counts = b.counts()
    assert counts['/clock'] == 400 and counts['/ssm/vehicle/odom'] == 399
    assert counts['/ssm/controller/log'] == 40 and counts['/ssm/controller/state'] == 1
    assert counts['/ssm/mocap/markers'] == 399 * 240 // 1000 + 1
    od = bag.odometry(b)
    assert 100_000_000 not in od.t_ns and len(od.t_ns) == 399
    x, y, h, _ = syn.front_pose(0.25)
    i = int(np.flatnonzero(od.t_ns == 250_000_000)[0])
    assert od.x[i] == pytest.approx(x - 0.075 * np.cos(h)) and od.theta[i] == pytest.approx(h)
    raw = messages_in(d)
    assert [t for t, _ in raw['/clock']] == [k * 1_000_000 for k in range(400)]
    t0, m0 = next(b.read('/ssm/controller/state'))
    assert (t0, m0.data) == (0, 'tracking')
    mk = bag.markers(b)
    assert mk.front.shape == (counts['/ssm/mocap/markers'], 3)
    assert np.isnan(mk.rear[7]).all() and np.isfinite(mk.front[7]).all()
    log = bag.named_scalars(b, '/ssm/controller/log')
    assert log['steer_error'] == pytest.approx(np.full(40, 0.01))
    js = bag.joint_states(b)
    assert set(js.position) == {'camera_arm', 'rear_steer'}


def test_metadata_yaml_is_rosbag2_v9(small_bag):
    d, _ = small_bag
    info = yaml.safe_load((d / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['bag_0.mcap']
    assert info['message_count'] == sum(t['message_count'] for t in info['topics_with_message_count'])
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    state = topics['/ssm/controller/state']['topic_metadata']
    assert state['type'] == 'std_msgs/msg/String' and state['serialization_format'] == 'cdr'
    assert state['offered_qos_profiles'][0]['durability'] == 'transient_local'
    odom = topics['/ssm/vehicle/odom']['topic_metadata']['offered_qos_profiles'][0]
    assert (odom['reliability'], odom['durability'], odom['depth']) == ('reliable', 'volatile', 1000)
    assert topics['/ssm/vehicle/odom']['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    assert info['custom_data'] == {'l_f': '0.075', 'l_r': '0.15'}


def test_definitions_embedded_as_ros2msg(small_bag):
    from mcap.reader import make_reader
    d, _ = small_bag
    with (d / 'bag_0.mcap').open('rb') as f:
        r = make_reader(f)
        assert r.get_header().profile == 'ros2'
        summary = r.get_summary()
        metas = {m.name: m.metadata for m in r.iter_metadata()}
    schemas = {s.name: s for s in summary.schemas.values()}
    odom = schemas['nav_msgs/msg/Odometry']
    assert odom.encoding == 'ros2msg'
    text = odom.data.decode()
    for dep in ('MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time',
                'MSG: geometry_msgs/TwistWithCovariance', 'float64[36] covariance'):
        assert dep in text
    ch = next(c for c in summary.channels.values() if c.topic == '/ssm/controller/state')
    assert ch.message_encoding == 'cdr'
    assert yaml.safe_load(ch.metadata['offered_qos_profiles'])[0]['durability'] == 'transient_local'
    assert 'serialized_metadata' in metas['rosbag2']


def test_anyreader_reads_it(small_bag):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    d, _ = small_bag
    with AnyReader([d], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        counts = {c.topic: c.msgcount for c in r.connections}
        con = next(c for c in r.connections if c.topic == '/ssm/vehicle/odom')
        _, t, raw = next(r.messages(connections=[con]))
        assert r.deserialize(raw, con.msgtype).header.stamp.nanosec == t
    assert counts['/ssm/vehicle/odom'] == 399


def test_cdr_stamp_matches_rclpy():
    from geometry_msgs.msg import PoseArray
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image, JointState
    rng = random.Random(4)
    for _ in range(50):
        sec, nsec = rng.randrange(0, 2**31 - 1), rng.randrange(0, 10**9)
        for cls in (Odometry, JointState, Image, PoseArray):
            m = cls()
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nsec
            m.header.frame_id = 'x' * rng.randrange(0, 9)
            assert stamp_ns(serialize_message(m)) == sec * 10**9 + nsec
        c = Clock()
        c.clock.sec, c.clock.nanosec = sec, nsec
        assert stamp_ns(serialize_message(c)) == sec * 10**9 + nsec


def test_missing_topic_lists_available(small_bag):
    b = bag.open_bag(small_bag[0])
    with pytest.raises(TopicNotFoundError, match=r'/ssm/camera/image_raw.*available: /clock'):
        list(b.read('/ssm/camera/image_raw'))


def test_missing_metadata_and_missing_bag_are_named(tmp_path, small_bag):
    import shutil
    d = tmp_path / 'copy'
    shutil.copytree(small_bag[0], d)
    (d / 'metadata.yaml').unlink()
    with pytest.raises(MetadataMissingError, match=r'scripts/bag repair'):
        bag.open_bag(d)
    with pytest.raises(BagNotFoundError):
        bag.open_bag(tmp_path / 'nothing')


def test_writer_refuses_to_overwrite(small_bag):
    with pytest.raises(BagWriteError):
        BagWriter(small_bag[0])


def test_chunks_bounded_and_flushed_before_close(tmp_path):
    """A writer not yet closed has handed every full chunk to the OS (crash safety)."""
    now = [0.0]
    w = BagWriter(tmp_path / 'b', max_chunk_bytes=8192, max_chunk_age_s=0.5,
                  wall_clock=lambda: now[0])
    rec = w.add_topic(TOPICS['/clock'])
    from rosgraph_msgs.msg import Clock
    data = serialize_message(Clock())
    for _ in range(2000):
        w.write(rec, 0, data)
    on_disk = w.mcap_path.stat().st_size
    assert on_disk >= 2000 * (len(data) + 31) - 8192 - 100
    w.write(rec, 0, data)
    size = w.mcap_path.stat().st_size
    now[0] = 0.6  # the open chunk is now older than max_chunk_age
    w.maybe_flush()
    assert w.mcap_path.stat().st_size > size
    w.close()
    b = bag.open_bag(tmp_path / 'b')  # closed: every message written is in the bag, readable
    assert b.counts() == {'/clock': 2001}
    assert b.verify() == 2001


def test_message_index_record_is_mcaps_own_bytes():
    from mcap.data_stream import RecordBuilder
    from mcap.records import MessageIndex

    from ssm_bag.chunks import message_index_record
    rng = random.Random(3)
    for n in (0, 1, 7, 300):
        entries = [(rng.randrange(1 << 62), rng.randrange(1 << 40)) for _ in range(n)]
        rb = RecordBuilder()
        MessageIndex(channel_id=5, records=entries).write(rb)
        assert message_index_record(5, [v for e in entries for v in e]) == rb.end()


def test_message_indexes_point_at_their_messages(tmp_path):
    # two streams (one of large messages), several chunks: every message index entry of the
    # file, read with mcap's own stream reader, names the log time of the message it points at
    import io

    from mcap.records import Chunk, Message, MessageIndex
    from mcap.stream_reader import StreamReader
    import zstandard

    from ssm_bag.chunks import StreamChunkWriter
    out = io.BytesIO()
    w = StreamChunkWriter(out, 'zstd')
    sid = w.register_schema('s', 'ros2msg', b'')
    small, big = (w.register_channel(t, 'cdr', sid, {}) for t in ('/small', '/big'))
    sent = {small: [], big: []}
    for k in range(500):
        for cid, size, stream in ((small, 40 + k % 7, 'main'), (big, 16_000, 'big')):
            data = bytes([k % 251]) * size
            w.add_message(stream, cid, k * 1000 + cid, data, k)
            sent[cid].append(data)
        if k % 97 == 96:
            w.close_all()
    w.finish()
    chunk, found = None, {small: [], big: []}
    for record in StreamReader(io.BytesIO(out.getvalue()), emit_chunks=True,
                               validate_crcs=True).records:
        if isinstance(record, Chunk):
            chunk = zstandard.ZstdDecompressor().decompress(record.data,
                                                            max_output_size=record.uncompressed_size)
        elif isinstance(record, MessageIndex):
            for log_time, offset in record.records:
                msg = next(StreamReader(io.BytesIO(chunk[offset:]), skip_magic=True).records)
                assert isinstance(msg, Message) and msg.log_time == log_time
                assert msg.channel_id == record.channel_id
                found[record.channel_id].append(msg.data)
    assert found == sent
