"""``nav_msgs/Odometry`` as serialized CDR bytes, without rclpy's message conversion.

rclpy turns an Odometry into a Python object with two 36-element covariance arrays on
every take (~20-40 us) and back on every publish; the 1 kHz odometry has three readers.
These helpers read and write the same bytes directly (``struct``): the plant publishes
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

NS_PER_S = 1_000_000_000
_ENCAP_LE = b'\x00\x01\x00\x00'
_COV = 36 * 8


class OdomDecodeError(ValueError):
    """The bytes are not a serialized nav_msgs/Odometry."""


def _strings_end(data, endian: str) -> int:
    """Offset (from the data start) of the pose: after the stamp and the two strings."""
    o = 8
    for _ in range(2):
        o = (o + 3) & ~3
        (n,) = struct.unpack_from(endian + 'I', data, 4 + o)
        o += 4 + n
    return (o + 7) & ~7


def read(data) -> tuple[int, tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], pose (x, y, z, qx, qy, qz, qw), twist (lx, ly, lz, ax, ay, az))``.

    Raises:
        OdomDecodeError: unknown encapsulation or too few bytes.
    """
    try:
        if data[0] != 0 or data[1] not in (0, 1):
            raise OdomDecodeError(f'unknown CDR encapsulation {bytes(data[:2]).hex()}')
        endian = '<' if data[1] == 1 else '>'
        sec, nsec = struct.unpack_from(endian + 'iI', data, 4)
        o = 4 + _strings_end(data, endian)
        pose = struct.unpack_from(endian + '7d', data, o)
        twist = struct.unpack_from(endian + '6d', data, o + 56 + _COV)
    except (struct.error, IndexError) as exc:
        raise OdomDecodeError(f'not a serialized nav_msgs/Odometry ({len(data)} bytes): {exc}') from None
    return sec * NS_PER_S + nsec, pose, twist


class OdomWriter:
    """Serialized Odometry with fixed frame ids; covariances and z components zero."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        head = bytearray(_ENCAP_LE + bytes(8))
        for s in (frame_id, child_frame_id):
            while (len(head) - 4) % 4:
                head.append(0)
            raw = s.encode() + b'\x00'
            head += struct.pack('<I', len(raw)) + raw
        while (len(head) - 4) % 8:
            head.append(0)
        self._pose_at = len(head)
        self._twist_at = self._pose_at + 56 + _COV
        self._buf = bytearray(head + bytes(56 + _COV + 48 + _COV))
        self._stamp = struct.Struct('<iI')
        self._pose = struct.Struct('<7d')
        self._twist = struct.Struct('<6d')

    def pack(self, t_ns: int, x: float, y: float, qx: float, qy: float, qz: float, qw: float,
             v_forward: float, v_left: float, omega: float) -> bytes:
        """The serialized message: stamp [ns], position, orientation, body twist."""
        if t_ns < 0:
            raise ValueError(f'negative time {t_ns} ns cannot be a ROS stamp')
        buf = self._buf
        self._stamp.pack_into(buf, 4, *divmod(int(t_ns), NS_PER_S))
        self._pose.pack_into(buf, self._pose_at, x, y, 0.0, qx, qy, qz, qw)
        self._twist.pack_into(buf, self._twist_at, v_forward, v_left, 0.0, 0.0, 0.0, omega)
        return bytes(buf)
