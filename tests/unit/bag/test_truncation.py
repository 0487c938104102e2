"""Damaged bags: refused with a named BagError, or repaired with the loss reported. No hang."""
from __future__ import annotations

import random
import re
import shutil
import signal
import struct
import subprocess
import sys

import pytest

import ssm_bag as bag
from ssm_bag.writer import MCAP_LIBRARY, BagWriter
from ssm_bag.errors import (BagCorruptError, BagError, BagTruncatedError, MetadataInvalidError,
                              MetadataMissingError, RepairError)
from ssm_bag.repair import repair
from ssm_common.topics import TOPICS
from bag_synth import Synth, messages_in, write_synth_bag

#: offset [bytes] of the first chunk: the 8-byte magic, then the header record (opcode 1 byte,
#: length 8 bytes, then the profile 'ros2' and the library name, each a 4-byte length + text)
#: end of the MCAP header: the writer puts the schema and channel records here, before any chunk
DEFINITIONS = 8 + 1 + 8 + (4 + len('ros2')) + (4 + len(MCAP_LIBRARY.encode()))


def _first_chunk(mcap_path) -> int:
    """Offset [B] of the first chunk record of an intact MCAP file (from its chunk index)."""
    from mcap.reader import SeekingReader
    with open(mcap_path, 'rb') as f:
        return min(c.chunk_start_offset for c in SeekingReader(f).get_summary().chunk_indexes)


@pytest.fixture(autouse=True)
def no_hang():
    """Fail instead of hanging: every test here must finish within 60 s."""
    def boom(*_):
        raise TimeoutError('test exceeded 60 s: something hangs')
    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.fixture(scope='module')
def intact(tmp_path_factory):
    d = tmp_path_factory.mktemp('trunc') / 'bag'
    write_synth_bag(d, Synth(steps=600, drop_odom=()), max_chunk_bytes=16384)
    return d, messages_in(d)


def _cut(src, dst, nbytes, keep_metadata=False):
    dst.mkdir()
    data = (src / 'bag_0.mcap').read_bytes()
    (dst / 'bag_0.mcap').write_bytes(data[:nbytes])
    if keep_metadata:
        shutil.copy(src / 'metadata.yaml', dst / 'metadata.yaml')
    return len(data)


def test_random_cuts_are_refused_or_repaired(intact, tmp_path):
    src, original = intact
    size = (src / 'bag_0.mcap').stat().st_size
    rng = random.Random(20240607)
    cuts = [rng.randrange(0, size) for _ in range(12)] + [0, 5, 30, size - 1, size - 20]
    repaired = 0
    for i, n in enumerate(cuts):
        d = tmp_path / f'cut{i}' / 'bag'
        d.parent.mkdir()
        _cut(src, d, n, keep_metadata=bool(i % 2))
        with pytest.raises(BagError, match='scripts/bag repair'):
            bag.open_bag(d)
        try:
            report = repair(d)
        except RepairError:
            assert n < 64, f'cut at {n} of {size} bytes refused although data was there'
            continue
        repaired += 1
        b = bag.open_bag(d)  # the repaired bag opens cleanly
        assert report.recovered_bytes + report.lost_tail_bytes == n
        assert report.lost_tail_bytes < 16384 + 4096 + (size - n if n > size - 64 else 0)
        got = messages_in(d) if sum(b.counts().values()) else {}
        for topic, msgs in got.items():
            # what was recovered is exactly a prefix of what was written, per topic
            assert msgs == original[topic][:len(msgs)]
            r = report.topics[topic]
            assert r.count == len(msgs) and r.last_ns == msgs[-1][0]
        clock = report.topics.get('/clock')
        if clock and clock.count:
            assert report.last_clock_ns == (clock.count - 1) * 1_000_000
            odom = report.topics['/ssm/vehicle/odom']
            assert odom.expected == clock.count and odom.missing == clock.count - odom.count
    assert repaired >= 10


def test_killed_writer_loses_only_the_open_chunk(tmp_path):
    """A writer that never closes (SIGKILL) leaves flushed chunks that repair recovers."""
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    d = tmp_path / 'bag'
    w = BagWriter(d, max_chunk_bytes=4096)
    rec = w.add_topic(TOPICS['/clock'])
    c = Clock()
    for k in range(1000):
        c.clock.nanosec = k * 1_000_000
        w.write(rec, k * 1_000_000, serialize_message(c))
    flushed_before = w.chunks_flushed
    # no close(): the process "dies" here; what reached the OS is on disk
    with pytest.raises((BagTruncatedError, MetadataMissingError)):
        bag.open_bag(d)
    report = repair(d)
    n = report.topics['/clock'].count
    per_chunk = 4096 // (len(serialize_message(c)) + 31)
    assert flushed_before > 0 and 1000 - n <= per_chunk + 1
    assert report.topics['/clock'].last_ns == (n - 1) * 1_000_000
    assert bag.open_bag(d).counts()['/clock'] == n


def test_intact_bag_needs_no_repair(intact):
    report = repair(intact[0])
    assert not report.rewritten and 'intact' in report.text()


def test_cli_refuses_damaged_bag_with_exit_code_2(intact, tmp_path):
    d = tmp_path / 'bag'
    _cut(intact[0], d, 40000)
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'info', str(d)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and 'scripts/bag repair' in out.stderr
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'repair', str(d)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 'recovered' in out.stdout
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(d)],
                         capture_output=True, text=True, timeout=60)
    # the synthetic run writes all topics of a step together: a chunk boundary cuts cleanly
    assert out.returncode == 0 and 'ok  /clock' in out.stdout and 'BAD' not in out.stdout
    holed = tmp_path / 'holed'
    write_synth_bag(holed, Synth(steps=300, drop_odom=(100, 101)))
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(holed)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    assert 'BAD /ssm/vehicle/odom: 298 messages, expected 300, missing 2 in 1 gaps' in out.stdout


def _copied(src, tmp_path):
    """A copy of the bag ``src`` at tmp_path/bag: its dir, its .mcap path and its bytes."""
    d = tmp_path / 'bag'
    shutil.copytree(src, d)
    mcap_path = d / 'bag_0.mcap'
    return d, mcap_path, bytearray(mcap_path.read_bytes())


def _summary_channel_schema_offset(data: bytes) -> int:
    """File offset of the first summary Channel record's ``schema_id`` field (u16)."""
    summary_start = struct.unpack_from('<Q', data, len(data) - 8 - 29 + 9)[0]
    at = summary_start
    while data[at] != 0x04:  # walk the summary's records (opcode u8, length u64, content)
        at += 9 + struct.unpack_from('<Q', data, at + 1)[0]
    return at + 9 + 2  # channel id (u16), then schema_id


def _damage_channel_schema(src, dst, zero_summary_crc: bool) -> None:
    shutil.copytree(src, dst)
    mcap_path = dst / 'bag_0.mcap'
    data = bytearray(mcap_path.read_bytes())
    at = _summary_channel_schema_offset(bytes(data))
    data[at:at + 2] = struct.pack('<H', 0x7777)  # a schema that the summary does not hold
    if zero_summary_crc:
        data[len(data) - 8 - 4:len(data) - 8] = bytes(4)  # footer CRC 0: "not computed"
    mcap_path.write_bytes(bytes(data))


@pytest.mark.parametrize('zero_summary_crc,says', [(False, 'fails its CRC'),
                                                    (True, 'channels without a message type')])
def test_a_damaged_summary_is_refused_and_repair_recovers_every_message(
        intact, tmp_path, zero_summary_crc, says):
    # a byte flipped in the index, not in the data: found by the fuzz test in CI, where it
    # raised a bare KeyError from open_bag instead of a BagError naming the repair command
    src, original = intact
    d = tmp_path / 'bag'
    _damage_channel_schema(src, d, zero_summary_crc)
    with pytest.raises(BagCorruptError, match=says) as exc:
        bag.open_bag(d)
    assert f'scripts/bag repair {d}' in str(exc.value)
    report = repair(d)
    assert report.rewritten and says.split()[0] in report.problem
    assert messages_in(d) == original  # the data section was intact: nothing is lost


def _with_metadata(src, dst, edit) -> None:
    shutil.copytree(src, dst)
    meta = dst / 'metadata.yaml'
    meta.write_bytes(edit(meta.read_bytes()))


def _set_field(name: str, value: str):
    pattern = re.compile(rb'(?m)^(  ' + name.encode() + rb':)[^\n]*')
    return lambda data: pattern.sub(rb'\1 ' + value.encode(), data, count=1)


@pytest.mark.parametrize('edit,says', [
    (lambda d: d.replace(b'jazzy', b'jazz\xff'), 'utf-8'),
    (_set_field('message_count', 'abc'), "message_count is 'abc'"),
    (_set_field('message_count', 'null'), 'message_count is None'),
    (_set_field('message_count', '.inf'), 'message_count is inf'),
    (_set_field('message_count', '-3'), 'message_count is -3'),
    (lambda d: d.replace(b'custom_data:', b'custom_data: abc\n  x_custom_data:'), "custom_data is 'abc'"),
    (lambda d: d.replace(b'custom_data:', b'custom_data: [1, 2]\n  x_custom_data:'),
     'custom_data is [1, 2]'),
    (lambda d: d.replace(b'topics_with_message_count:', b'topics_with_message_count: 5\n  x_topics:'),
     'topics_with_message_count is missing or not a list'),
    (lambda d: b'- just a list\n', 'no rosbag2_bagfile_information'),
])
def test_a_damaged_metadata_yaml_is_refused_by_name_and_repaired(intact, tmp_path, edit, says):
    # found by review: these raised UnicodeDecodeError, ValueError, TypeError or
    # OverflowError from open_bag, and repair died on the very file it exists to fix
    src, original = intact
    d = tmp_path / 'bag'
    _with_metadata(src, d, edit)
    with pytest.raises(MetadataInvalidError, match=re.escape(says)) as exc:
        bag.open_bag(d)
    assert 'metadata.yaml' in str(exc.value) and f'scripts/bag repair {d}' in str(exc.value)
    report = repair(d)
    assert report.rewritten and messages_in(d) == original


def test_custom_data_survives_a_repair_of_an_otherwise_broken_metadata_yaml(intact, tmp_path):
    src, _ = intact
    d = tmp_path / 'bag'
    _with_metadata(src, d, _set_field('message_count', 'abc'))
    repair(d)
    assert bag.open_bag(d).custom_data == bag.open_bag(src).custom_data == {'l_f': '0.075',
                                                                             'l_r': '0.15'}


def test_an_unknown_type_in_an_index_without_crc_is_refused_and_repaired(intact, tmp_path):
    # the summary's copy of a schema name damaged, in a file whose writer computed no
    # summary CRC: open_bag cannot tell, but verify (and so repair) must, and decoding
    # must raise a BagError, not rosbags' KeyError
    src, original = intact
    d, mcap_path, data = _copied(src, tmp_path)
    summary_start = struct.unpack_from('<Q', data, len(data) - 8 - 29 + 9)[0]
    at = data.index(b'nav_msgs/msg/Odometry', summary_start)
    data[at:at + 3] = b'dav'
    data[len(data) - 12:len(data) - 8] = bytes(4)
    mcap_path.write_bytes(bytes(data))
    b = bag.open_bag(d)
    with pytest.raises(BagCorruptError, match=r'/ssm/vehicle/odom \(dav_msgs/msg/Odometry\)'):
        b.verify()
    with pytest.raises(BagCorruptError, match='not a ROS 2 Jazzy standard message type'):
        bag.odometry(b)
    assert repair(d).rewritten  # the data section's own schema record is intact
    assert messages_in(d) == original


def test_a_malformed_message_is_a_named_error_that_points_to_the_raw_bytes(tmp_path):
    d = tmp_path / 'bag'
    w = BagWriter(d)
    rec = w.add_topic(TOPICS['/ssm/vehicle/odom'])
    w.write(rec, 0, b'\x00\x01\x00\x00' + bytes(10))  # CDR header, then a message cut short
    w.close()
    b = bag.open_bag(d)
    assert b.verify() == 1  # the file is sound
    with pytest.raises(BagCorruptError, match=r"not a valid nav_msgs/msg/Odometry .*read_raw\('/ssm/vehicle/odom'\)"):
        list(b.read('/ssm/vehicle/odom'))
    assert [data for _, data in b.read_raw('/ssm/vehicle/odom')] == [b'\x00\x01\x00\x00' + bytes(10)]


@pytest.mark.parametrize('dropped,verdict,says', [
    (1, 0, 'ok  /ssm/vehicle/odom: 299 messages, expected 300, 1 short at the end (the run stopped mid-pipeline), missing 0'),
    (5, 1, 'BAD /ssm/vehicle/odom: 295 messages, expected 300, 5 missing at the end, missing 0'),
])
def test_check_tells_a_short_end_from_a_loss(tmp_path, dropped, verdict, says):
    # a run stopped by a signal (or repaired) ends mid-pipeline: a topic a step or two short
    # of /clock at the end is not a loss; found by a new-user walk-through, where such a bag
    # said "BAD ... missing 0 in 0 gaps" with no reason
    d = tmp_path / 'bag'
    write_synth_bag(d, Synth(steps=300, drop_odom=tuple(range(300 - dropped, 300))))
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(d)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == verdict and says in out.stdout, out.stdout


def test_a_bag_missing_only_its_metadata_loses_no_bytes(intact, tmp_path):
    src, original = intact
    d = tmp_path / 'bag'
    shutil.copytree(src, d)
    (d / 'metadata.yaml').unlink()
    report = repair(d)
    assert report.rewritten and messages_in(d) == original
    assert report.lost_tail_bytes == 0 and 'lost tail 0 bytes' in report.text()  # the index is rebuilt, not lost


@pytest.mark.parametrize('cut_summary', [False, True], ids=['indexed', 'killed-recorder'])
def test_a_damaged_stretch_mid_file_costs_only_its_chunks(intact, tmp_path, cut_summary):
    # new-user walk-through: 4 KiB overwritten at 20 MB of a 54 MB bag lost all 35 MB after it
    src, original = intact
    d, mcap_path, data = _copied(src, tmp_path)
    at = len(data) // 3
    data[at:at + 4096] = random.Random(5).randbytes(4096)
    if cut_summary:  # and no index: a recorder killed after the damage was written
        data = data[:len(data) * 3 // 4]
        (d / 'metadata.yaml').unlink()
    mcap_path.write_bytes(bytes(data))
    report = repair(d)
    assert report.rewritten and report.skipped_ranges and report.skipped_bytes < 16384 + 2 * 4096
    assert report.skipped_ranges[0][0] <= at
    assert report.recovered_bytes + report.skipped_bytes + report.lost_tail_bytes == len(data)
    got = messages_in(d)
    for topic, msgs in got.items():
        it = iter(original[topic])
        assert all(any(m == o for o in it) for m in msgs), topic  # exact, in order
    assert report.topics['/clock'].gaps == 1  # a hole, then what followed the damage
    if not cut_summary:  # everything after the damaged chunk is back
        lost = sum(len(original[t]) for t in original) - sum(len(m) for m in got.values())
        assert 0 < lost < 150  # one or two 16 KiB chunks' worth, out of 2605 messages
        assert got['/clock'][-1] == original['/clock'][-1]
    assert 'skipped' in report.text() and 'holes' in report.text()
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(d)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and 'in 1 gaps' in out.stdout  # the hole is not hidden


def test_lost_first_messages_are_reported_by_check_and_repair(intact, tmp_path):
    # review: the expected count started at the first recovered stamp, so a repaired bag
    # whose first chunk was lost looked complete
    src, original = intact
    d, mcap_path, data = _copied(src, tmp_path)
    first = _first_chunk(mcap_path)
    assert first > DEFINITIONS  # the definitions come first, outside the chunks
    data[first:first + 4096] = bytes(4096)  # zeros over the first chunk's header
    mcap_path.write_bytes(bytes(data))
    report = repair(d)
    assert report.rewritten and report.skipped_ranges[0][0] == first
    assert report.topics['/clock'].missing > 0 and report.topics['/clock'].first_ns > 0
    out = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(d)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and re.search(r'BAD /clock: \d+ messages, expected 600, \d+ missing at the start', out.stdout), out.stdout


def test_messages_whose_channel_definitions_were_lost_are_counted(intact, tmp_path):
    src, _ = intact
    d = tmp_path / 'bag'
    shutil.copytree(src, d)
    (d / 'metadata.yaml').unlink()
    mcap_path = d / 'bag_0.mcap'
    data = bytearray(mcap_path.read_bytes())
    data[DEFINITIONS:DEFINITIONS + 4096] = bytes(4096)  # the schema and channel records
    mcap_path.write_bytes(bytes(data[:len(data) // 2]))  # and no index: a killed recorder
    report = repair(d)
    assert report.unattributed > 0 and report.messages == 0
    assert f'dropped {report.unattributed} readable messages whose channel' in report.text()
