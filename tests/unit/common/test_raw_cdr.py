"""ssm_common.raw_cdr: hand-serialized JointState / Image / Clock equal the canonical CDR
(rosbags' serializer, which zeroes padding like the DDS wire does) and deserialize in rclpy to
the same message; the readers decode whatever rclpy serializes (either byte order) and refuse
broken input by name.

``rclpy.serialization.serialize_message`` itself is no byte oracle: it leaves padding and a
few trailing bytes of its buffer uninitialised (the payload on the wire has zeros there).
"""
from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState

from ssm_common import raw_cdr, stamps

STAMPS = st.integers(min_value=0, max_value=2**31 * 10**9 - 1)
TEXT = st.text(alphabet=st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'), max_size=12)  # C strings
NAMES = st.lists(TEXT, min_size=0, max_size=6)
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)


TS = get_typestore(Stores.ROS2_JAZZY)


def _canonical(t_ns: int, frame: str, type_name: str, **fields) -> bytes:
    """Canonical CDR of a Header-first message from rosbags' Jazzy typestore."""
    header = TS.types['std_msgs/msg/Header'](
        stamp=TS.types['builtin_interfaces/msg/Time'](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
        frame_id=frame)
    return bytes(TS.serialize_cdr(TS.types[type_name](header=header, **fields), type_name))


def _same_floats(a, b) -> bool:
    return struct.pack(f'<{len(a)}d', *a) == struct.pack(f'<{len(b)}d', *b)


def _joint_state(t_ns, frame, names, pos, vel, eff=()) -> JointState:
    m = JointState()
    stamps.to_msg(t_ns, m.header.stamp)
    m.header.frame_id = frame
    m.name, m.position, m.velocity, m.effort = list(names), list(pos), list(vel), list(eff)
    return m


@settings(max_examples=200, deadline=None)
@given(t=STAMPS, frame=TEXT, names=NAMES, with_velocity=st.booleans(),
       data=st.data())
def test_joint_state_writer_gives_rclpys_bytes(t, frame, names, with_velocity, data):
    pos = data.draw(st.lists(FLOATS, min_size=len(names), max_size=len(names)))
    vel = data.draw(st.lists(FLOATS, min_size=len(names), max_size=len(names))) if with_velocity else []
    mine = raw_cdr.JointStateWriter(names, frame, velocity=with_velocity).pack(t, pos, vel)
    arrays = {k: np.array(v, dtype=np.float64) for k, v in
              (('position', pos), ('velocity', vel), ('effort', []))}
    assert mine == _canonical(t, frame, 'sensor_msgs/msg/JointState', name=list(names), **arrays)
    back = deserialize_message(mine, JointState)
    assert (stamps.from_msg(back.header.stamp), back.header.frame_id, list(back.name)) == (t, frame, names)
    assert _same_floats(back.position, pos) and _same_floats(back.velocity, vel)


@settings(max_examples=200, deadline=None)
@given(t=STAMPS, frame=TEXT, names=NAMES, data=st.data())
def test_read_joint_state_decodes_any_serialized_joint_state(t, frame, names, data):
    pos = data.draw(st.lists(FLOATS, max_size=5))
    vel = data.draw(st.lists(FLOATS, max_size=5))
    eff = data.draw(st.lists(FLOATS, max_size=5))
    got = raw_cdr.read_joint_state(serialize_message(_joint_state(t, frame, names, pos, vel, eff)))
    assert (got.t_ns, got.frame_id, got.name) == (t, frame, tuple(names))
    assert _same_floats(got.position, pos) and _same_floats(got.velocity, vel)
    assert _same_floats(got.effort, eff)


def test_writer_is_reusable_and_checks_its_input():
    w = raw_cdr.JointStateWriter(['a', 'b'], velocity=True)
    first = w.pack(1, [1.0, 2.0], [3.0, 4.0])
    w.pack(2, [5.0, 6.0], [7.0, 8.0])
    assert raw_cdr.read_joint_state(first).position == (1.0, 2.0)  # not overwritten
    with pytest.raises(ValueError, match='needs 2 values'):
        w.pack(3, [1.0], [2.0, 3.0])
    with pytest.raises(ValueError, match='negative time'):
        w.pack(-1, [1.0, 2.0], [3.0, 4.0])
    with pytest.raises(ValueError, match='NUL'):
        raw_cdr.JointStateWriter(['a\x00b'])


@settings(max_examples=100, deadline=None)
@given(t=STAMPS, frame=TEXT, h=st.integers(1, 40), w=st.integers(1, 40),
       seed=st.integers(0, 255))
def test_image_writer_gives_rclpys_bytes_and_reads_back(t, frame, h, w, seed):
    pixels = bytes((seed + i * 7) % 256 for i in range(h * w))
    ref = Image(height=h, width=w, encoding='mono8', step=w, data=pixels)
    ref.header.frame_id = frame
    stamps.to_msg(t, ref.header.stamp)
    mine = raw_cdr.ImageWriter(frame, h, w, 'mono8').pack(t, pixels)
    assert mine == _canonical(t, frame, 'sensor_msgs/msg/Image', height=h, width=w, encoding='mono8',
                              is_bigendian=0, step=w, data=np.frombuffer(pixels, dtype=np.uint8))
    assert bytes(deserialize_message(mine, Image).data) == pixels
    got = raw_cdr.read_image(mine)
    assert (got.t_ns, got.frame_id, got.height, got.width, got.encoding, got.is_bigendian,
            got.step, bytes(got.data)) == (t, frame, h, w, 'mono8', 0, w, pixels)


def test_image_of_another_driver_decodes():
    """A colour image with padding rows, as a real driver may send it."""
    ref = Image(height=2, width=3, encoding='bgr8', step=12, data=bytes(range(24)), is_bigendian=1)
    ref.header.frame_id = 'cam0_optical'
    got = raw_cdr.read_image(serialize_message(ref))
    assert (got.encoding, got.step, got.is_bigendian, bytes(got.data)) == ('bgr8', 12, 1, bytes(range(24)))
    with pytest.raises(ValueError, match='expected 6'):
        raw_cdr.ImageWriter('', 2, 3, 'mono8').pack(0, b'12345')


@given(t=STAMPS)
def test_clock(t):
    c = Clock()
    stamps.to_msg(t, c.clock)
    assert raw_cdr.ClockWriter().pack(t) == serialize_message(c)  # no padding in a Clock
    assert raw_cdr.clock_ns(serialize_message(c)) == t


def _big_endian_joint_state() -> bytes:
    """JointState(stamp 3 s + 5 ns, frame 'f', name ['ab'], position [1.5]) in big-endian CDR."""
    body = struct.pack('>iI', 3, 5) + struct.pack('>I', 2) + b'f\x00' + b'\x00\x00'
    body += struct.pack('>I', 1) + struct.pack('>I', 3) + b'ab\x00' + b'\x00'
    body += struct.pack('>I', 1) + struct.pack('>d', 1.5)  # count at 28, doubles at 32
    body += struct.pack('>I', 0) + struct.pack('>I', 0)
    return b'\x00\x00\x00\x00' + body


def test_big_endian_input_decodes():
    got = raw_cdr.read_joint_state(_big_endian_joint_state())
    assert got == raw_cdr.JointStateData(3 * 10**9 + 5, 'f', ('ab',), (1.5,), (), ())


@pytest.mark.parametrize('cut', [0, 3, 4, 11, 20, 40, -9, -1])
def test_truncated_or_foreign_bytes_are_refused_by_name(cut):
    whole = raw_cdr.JointStateWriter(['camera_arm', 'rear_steer'], 'base', velocity=True).pack(
        7, [0.1, 0.2], [1.0, 2.0])
    with pytest.raises(raw_cdr.CdrDecodeError, match='sensor_msgs/JointState'):
        raw_cdr.read_joint_state(whole[:cut])


def test_unknown_encapsulation_and_absurd_counts_are_refused():
    whole = bytearray(serialize_message(_joint_state(7, '', ['a'], [0.1], [])))
    whole[1] = 7
    with pytest.raises(raw_cdr.CdrDecodeError, match='encapsulation'):
        raw_cdr.read_joint_state(bytes(whole))
    huge = bytearray(raw_cdr.JointStateWriter(['a']).pack(7, [0.1]))
    struct.pack_into('<I', huge, 4 + 16, 10**9)  # name count, after stamp and frame_id ''
    with pytest.raises(raw_cdr.CdrDecodeError, match='runs past the end'):
        raw_cdr.read_joint_state(bytes(huge))
    msg = Image(height=1, width=1, encoding='mono8', step=1, data=b'\x01')
    msg.header.stamp.sec, msg.header.stamp.nanosec = 3, 5
    img = serialize_message(msg)
    with pytest.raises(raw_cdr.CdrDecodeError, match='sensor_msgs/Image'):
        raw_cdr.read_image(img[:-1])
    assert raw_cdr.clock_ns(img) == 3_000_000_005  # any Header-first message has its stamp read


@settings(max_examples=300, deadline=None, derandomize=True)
@given(data=st.one_of(st.binary(max_size=200),
                      st.binary(max_size=60).map(lambda b: b'\x00\x01\x00\x00' + b)))
def test_any_bytes_decode_or_raise_cdr_decode_error(data):
    for reader in (raw_cdr.read_joint_state, raw_cdr.read_image, raw_cdr.clock_ns):
        try:
            reader(data)
        except raw_cdr.CdrDecodeError:
            pass


@settings(max_examples=100, deadline=None)
@given(t=STAMPS, frame=TEXT, points=st.lists(st.tuples(FLOATS, FLOATS, FLOATS), min_size=0, max_size=4))
def test_pose_array_writer_gives_canonical_bytes(t, frame, points):
    mine = raw_cdr.PoseArrayWriter(frame, len(points)).pack(t, points)
    pose, point, quat = (TS.types[f'geometry_msgs/msg/{n}'] for n in ('Pose', 'Point', 'Quaternion'))
    poses = [pose(position=point(x=x, y=y, z=z), orientation=quat(x=0.0, y=0.0, z=0.0, w=1.0))
             for x, y, z in points]
    assert mine == _canonical(t, frame, 'geometry_msgs/msg/PoseArray', poses=poses)
    with pytest.raises(ValueError, match='poses got'):
        raw_cdr.PoseArrayWriter(frame, len(points)).pack(t, points + [(0.0, 0.0, 0.0)])
