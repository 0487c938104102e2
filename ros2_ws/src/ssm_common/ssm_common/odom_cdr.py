"""``nav_msgs/Odometry`` as serialized CDR bytes, without rclpy's message conversion.

rclpy turns an Odometry into a Python object with two 36-element covariance arrays on
every take (~20-40 us) and back on every publish; the 1 kHz odometry has three readers.
These helpers read and write the same bytes directly (with :mod:`ssm_common.raw_cdr`'s
builder and reader, as the other hot-path messages): the plant publishes
``OdomWriter.pack(...)`` with ``Publisher.publish(bytes)``, the camera and mocap read it from
raw subscriptions with ``read``. The bytes are exactly what ``rclpy.serialization`` makes of
the equivalent message (a unit test compares them), so readers elsewhere (the recorder,
``ros2 topic echo``) see no difference.

Layout (XCDR1, after the 4-byte encapsulation header; alignment relative to the data):
``header.stamp`` (int32 sec, uint32 nanosec), ``header.frame_id`` and ``child_frame_id``
(uint32 length incl. NUL, chars), then at 8-byte alignment ``pose.pose`` (7 doubles),
``pose.covariance`` (36 doubles), ``twist.twist`` (6 doubles), ``twist.covariance`` (36).
"""
from __future__ import annotations

import struct

from ssm_common import raw_cdr

NS_PER_S = raw_cdr.NS_PER_S
_COV = 36 * 8


class OdomDecodeError(raw_cdr.CdrDecodeError):
    """The bytes are not a serialized nav_msgs/Odometry."""


def read(data) -> tuple[int, tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], pose (x, y, z, qx, qy, qz, qw), twist (lx, ly, lz, ax, ay, az))``.

    Raises:
        OdomDecodeError: unknown encapsulation or too few bytes.
    """
    try:
        r = raw_cdr.CdrReader(data, 'nav_msgs/Odometry')
        t_ns = r.stamp_ns()
        r.skip_string()  # header.frame_id
        r.skip_string()  # child_frame_id
        pose = r.take('7d', 56, 8)
        r.skip(_COV)
        twist = r.take('6d', 48, 8)
    except raw_cdr.CdrDecodeError as exc:
        raise OdomDecodeError(str(exc)) from None
    return t_ns, pose, twist


class OdomWriter:
    """Serialized Odometry with fixed frame ids; covariances and z components zero."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        b = raw_cdr.CdrBuilder()
        b.header(frame_id)
        b.string(child_frame_id)
        b.align(8)
        self._pose_at = len(b.buf)
        self._twist_at = self._pose_at + 56 + _COV
        self._buf = b.buf + bytes(56 + _COV + 48 + _COV)
        self._stamp = struct.Struct('<iI')
        self._pose = struct.Struct('<7d')
        self._twist = struct.Struct('<6d')

    def pack(self, t_ns: int, x: float, y: float, qx: float, qy: float, qz: float, qw: float,
             v_forward: float, v_left: float, omega: float) -> bytes:
        """The serialized message: stamp [ns], position, orientation, body twist."""
        buf = self._buf
        self._stamp.pack_into(buf, 4, *raw_cdr.split_stamp(t_ns))
        self._pose.pack_into(buf, self._pose_at, x, y, 0.0, qx, qy, qz, qw)
        self._twist.pack_into(buf, self._twist_at, v_forward, v_left, 0.0, 0.0, 0.0, omega)
        return bytes(buf)
