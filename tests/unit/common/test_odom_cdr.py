"""ssm_common.odom_cdr: the plant's hand-serialized odometry equals rclpy's, and reads back."""
from __future__ import annotations

import math
import random
import struct

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from ssm_common import odom_cdr, stamps


def _msg(t, x, y, qx, qy, qz, qw, vf, vl, w, frame='course', child='base_link'):
    o = Odometry()
    o.header.frame_id, o.child_frame_id = frame, child
    stamps.to_msg(t, o.header.stamp)
    p = o.pose.pose
    p.position.x, p.position.y = x, y
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = qx, qy, qz, qw
    tw = o.twist.twist
    tw.linear.x, tw.linear.y, tw.angular.z = vf, vl, w
    return o


def _bits(values):
    return struct.pack(f'<{len(values)}d', *values)


CASES = [[float('nan'), -0.0, 1e300, 0.0, 0.0, 0.0, 1.0, float('inf'), -5e-324]] + \
    [[random.Random(i).uniform(-9, 9) for _ in range(9)] for i in range(50)]


@pytest.mark.parametrize('vals', CASES)
def test_pack_deserializes_to_the_same_message_bit_for_bit(vals):
    t = 1_234_567_000_000
    mine = odom_cdr.OdomWriter('course', 'base_link').pack(t, *vals)
    ref = serialize_message(_msg(t, *vals))
    assert len(mine) == len(ref)
    back = deserialize_message(mine, Odometry)
    assert stamps.from_msg(back.header.stamp) == t
    assert (back.header.frame_id, back.child_frame_id) == ('course', 'base_link')
    p, q, tw = back.pose.pose.position, back.pose.pose.orientation, back.twist.twist
    assert _bits([p.x, p.y, q.x, q.y, q.z, q.w, tw.linear.x, tw.linear.y, tw.angular.z]) == _bits(vals)
    assert p.z == 0.0 and not any(back.pose.covariance) and not any(back.twist.covariance)
    # rclpy leaves its alignment padding uninitialised; every other byte is equal
    pad = set(range(38, 44))
    assert [b for i, b in enumerate(mine) if i not in pad] == [b for i, b in enumerate(ref) if i not in pad]


@pytest.mark.parametrize('frame,child', [('course', 'base_link'), ('', ''), ('x', 'abcdefgh'), ('odom', 'a')])
def test_read_gives_the_fields_of_any_serialized_odometry(frame, child):
    vals = [0.5, -1.5, 0.0, 0.0, math.sin(0.3), math.cos(0.3), 2.0, -0.25, 1.75]
    t, pose, twist = odom_cdr.read(serialize_message(_msg(7_000_001, *vals, frame=frame, child=child)))
    assert t == 7_000_001
    assert _bits([pose[0], pose[1], *pose[3:], twist[0], twist[1], twist[5]]) == _bits(vals)


@pytest.mark.parametrize('data', [b'', b'\x00\x01\x00\x00' + bytes(10), b'\x07\x07\x00\x00' + bytes(800)])
def test_read_refuses_what_is_not_an_odometry(data):
    with pytest.raises(odom_cdr.OdomDecodeError):
        odom_cdr.read(data)


def test_negative_stamp_is_refused():
    with pytest.raises(ValueError):
        odom_cdr.OdomWriter('course', 'base_link').pack(-1, *CASES[1])
