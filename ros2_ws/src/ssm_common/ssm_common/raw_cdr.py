"""Standard messages of the 1 kHz path as serialized CDR bytes, without rclpy's conversion.

Every 1 kHz hop of the graph used to pay for rclpy turning a Python message object into a
C struct on publish, and back into a new Python object on every take (property setters with
type checks, one per field). Publishing the serialized bytes (``Publisher.publish(bytes)``)
and reading raw subscriptions (``create_subscription(..., raw=True)``) skips both: in a
five-process skeleton of the graph with no computing at all this alone took the lockstep
rate from ~980 to ~1530 steps/s (docs/BENCHMARK.md). The bytes are exactly what
``rclpy.serialization.serialize_message`` makes of the same message (unit tests compare
them), so every other reader (the recorder, ``ros2 topic echo``, rosbags, Foxglove) sees no
difference, and the readers accept any standard publisher (e.g. a real camera driver).

Types: ``sensor_msgs/JointState``, ``sensor_msgs/Image``, ``rosgraph_msgs/Clock``,
``geometry_msgs/PoseArray`` (written only); ``nav_msgs/Odometry`` is in
:mod:`ssm_common.odom_cdr`.

Layout (XCDR1 / plain CDR): a 4-byte encapsulation header (``00 01`` little endian, ``00 00``
big endian, then two option bytes), then the fields in declaration order, each aligned to
its own size relative to the first byte after the header. ``string``: uint32 length
including the NUL, the bytes, NUL. ``T[]``: uint32 count, then the elements (aligned to T).
"""
from __future__ import annotations

import struct
from typing import NamedTuple, Sequence

NS_PER_S = 1_000_000_000
ENCAP_LE = b'\x00\x01\x00\x00'
_STAMP_LE = struct.Struct('<iI')
_STAMP_BE = struct.Struct('>iI')


class CdrDecodeError(ValueError):
    """The bytes are not a serialized message of the expected type."""


# --- writing --------------------------------------------------------------------------
class CdrBuilder:
    """Little-endian CDR serializer for the few field kinds used here (and in ``odom_cdr``)."""

    def __init__(self) -> None:
        self.buf = bytearray(ENCAP_LE)

    def align(self, n: int) -> None:
        while (len(self.buf) - 4) % n:
            self.buf.append(0)

    def u32(self, value: int) -> None:
        self.align(4)
        self.buf += struct.pack('<I', value)

    def u8(self, value: int) -> None:
        self.buf.append(value)

    def string(self, text: str) -> None:
        if '\x00' in text:
            raise ValueError(f'{text!r}: a ROS string cannot hold a NUL character')
        raw = text.encode() + b'\x00'
        self.u32(len(raw))
        self.buf += raw

    def doubles(self, values: Sequence[float]) -> int:
        """A float64[] sequence; returns the offset of its first element."""
        self.u32(len(values))
        if values:
            self.align(8)
        at = len(self.buf)
        self.buf += struct.pack(f'<{len(values)}d', *values)
        return at

    def header(self, frame_id: str) -> None:
        """std_msgs/Header with a zero stamp (filled per message at bytes 4..12)."""
        self.buf += bytes(8)
        self.string(frame_id)


def split_stamp(t_ns: int) -> tuple[int, int]:
    """``(sec, nanosec)`` of a ROS stamp for ``t_ns`` [ns]; ValueError when negative."""
    if t_ns < 0:
        raise ValueError(f'negative time {t_ns} ns cannot be a ROS stamp')
    return divmod(int(t_ns), NS_PER_S)


class ClockWriter:
    """Serialized ``rosgraph_msgs/Clock``."""

    def __init__(self) -> None:
        self._buf = bytearray(ENCAP_LE + bytes(8))

    def pack(self, t_ns: int) -> bytes:
        """The message for time ``t_ns`` [ns]."""
        _STAMP_LE.pack_into(self._buf, 4, *split_stamp(t_ns))
        return bytes(self._buf)


class JointStateWriter:
    """Serialized ``sensor_msgs/JointState`` with fixed names and fixed array lengths.

    Args:
        names: ``name[]``.
        frame_id: ``header.frame_id``.
        velocity: whether ``velocity[]`` has one value per name (else it is empty);
            ``position[]`` always has one value per name, ``effort[]`` is empty.
    """

    def __init__(self, names: Sequence[str], frame_id: str = '', velocity: bool = False) -> None:
        n = len(names)
        b = CdrBuilder()
        b.header(frame_id)
        b.u32(n)
        for name in names:
            b.string(name)
        self._position_at = b.doubles([0.0] * n)
        self._velocity_at = b.doubles([0.0] * n if velocity else [])
        b.u32(0)  # effort[]
        self._buf = b.buf
        self._values = struct.Struct(f'<{n}d')
        self._n = n
        self._velocity = velocity

    def pack(self, t_ns: int, position: Sequence[float], velocity: Sequence[float] = ()) -> bytes:
        """The message at ``t_ns`` [ns] with ``position`` (and ``velocity``) in name order.

        Raises:
            ValueError: a negative time, or a wrong number of values.
        """
        buf = self._buf
        _STAMP_LE.pack_into(buf, 4, *split_stamp(t_ns))
        try:
            self._values.pack_into(buf, self._position_at, *position)
            if self._velocity:
                self._values.pack_into(buf, self._velocity_at, *velocity)
        except struct.error as exc:
            raise ValueError(f'JointState of {self._n} names needs {self._n} values '
                             f'per array: {exc}') from None
        return bytes(buf)


class ImageWriter:
    """Serialized ``sensor_msgs/Image`` of a fixed size and encoding (``step`` = width x bpp)."""

    def __init__(self, frame_id: str, height: int, width: int, encoding: str,
                 bytes_per_pixel: int = 1) -> None:
        b = CdrBuilder()
        b.header(frame_id)
        b.u32(height)
        b.u32(width)
        b.string(encoding)
        b.u8(0)  # is_bigendian
        step = width * bytes_per_pixel
        b.u32(step)
        self.size = height * step
        b.u32(self.size)
        self._head = b.buf

    def pack(self, t_ns: int, data: bytes | bytearray | memoryview) -> bytes:
        """The message at ``t_ns`` [ns] with ``data`` (exactly ``height x step`` bytes).

        Raises:
            ValueError: a negative time or a wrong data size.
        """
        if len(data) != self.size:
            raise ValueError(f'image data has {len(data)} bytes, expected {self.size}')
        _STAMP_LE.pack_into(self._head, 4, *split_stamp(t_ns))
        return bytes(self._head) + bytes(data)


class PoseArrayWriter:
    """Serialized ``geometry_msgs/PoseArray`` of ``count`` positions with identity orientation."""

    def __init__(self, frame_id: str, count: int) -> None:
        b = CdrBuilder()
        b.header(frame_id)
        b.u32(count)
        if count:
            b.align(8)  # as for any sequence: no padding after an empty one
        self._poses_at = len(b.buf)
        b.buf += struct.pack('<7d', 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0) * count
        self._buf = b.buf
        self._count = count
        self._point = struct.Struct('<3d')

    def pack(self, t_ns: int, positions: Sequence[Sequence[float]]) -> bytes:
        """The message at ``t_ns`` [ns] with ``positions[i] = (x, y, z)`` [m] of pose i.

        Raises:
            ValueError: a negative time or not ``count`` positions of three values.
        """
        if len(positions) != self._count:
            raise ValueError(f'PoseArray of {self._count} poses got {len(positions)} positions')
        buf = self._buf
        _STAMP_LE.pack_into(buf, 4, *split_stamp(t_ns))
        try:
            for i, xyz in enumerate(positions):
                self._point.pack_into(buf, self._poses_at + 56 * i, *xyz)
        except struct.error as exc:
            raise ValueError(f'a position needs (x, y, z): {exc}') from None
        return bytes(buf)


# --- reading --------------------------------------------------------------------------
class CdrReader:
    """Cursor over serialized CDR (either byte order); ``take`` reads ``fmt`` (``size``
    bytes) at the next ``align``-aligned offset. Errors are ``CdrDecodeError`` naming
    ``type_name``."""

    __slots__ = ('data', 'pos', 'end', 'type_name')

    def __init__(self, data, type_name: str) -> None:
        self.data = data
        self.type_name = type_name
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise self.error(f'unknown CDR encapsulation {bytes(data[:2]).hex()}')
        self.end = '<' if data[1] == 1 else '>'
        self.pos = 4

    def error(self, why: str) -> CdrDecodeError:
        return CdrDecodeError(f'not a serialized {self.type_name} ({len(self.data)} bytes): {why}')

    def take(self, fmt: str, size: int, align: int):
        pos = self.pos
        pos += -(pos - 4) % align
        try:
            values = struct.unpack_from(self.end + fmt, self.data, pos)
        except struct.error as exc:
            raise self.error(str(exc)) from None
        self.pos = pos + size
        return values

    def stamp_ns(self) -> int:
        sec, nsec = self.take('iI', 8, 4)
        return sec * NS_PER_S + nsec

    def u32(self) -> int:
        return self.take('I', 4, 4)[0]

    def u8(self) -> int:
        return self.take('B', 1, 1)[0]

    def count(self, item_size: int) -> int:
        n = self.u32()
        if n * item_size > len(self.data) - self.pos:
            raise self.error(f'sequence of {n} elements runs past the end')
        return n

    def string(self) -> str:
        n = self.count(1)
        raw = bytes(self.data[self.pos:self.pos + n])
        self.pos += n
        if n == 0 or raw[-1] != 0:
            raise self.error('string without its terminating NUL')
        try:
            return raw[:-1].decode()
        except UnicodeDecodeError as exc:
            raise self.error(f'string is not UTF-8: {exc}') from None

    def skip_string(self) -> None:
        """Step over a string without decoding it."""
        n = self.count(1)  # (advances past the length first)
        self.pos += n

    def skip(self, size: int) -> None:
        """Step over ``size`` bytes (a later read past the end fails)."""
        self.pos += size

    def doubles(self) -> tuple[float, ...]:
        n = self.count(8)
        return self.take(f'{n}d', 8 * n, 8) if n else ()

    def octets(self) -> memoryview:
        n = self.count(1)
        view = memoryview(self.data)[self.pos:self.pos + n]
        self.pos += n
        return view


def clock_ns(data) -> int:
    """Time [ns] of a serialized ``rosgraph_msgs/Clock``, or the stamp of any message that
    starts with a ``std_msgs/Header`` (the first 8 bytes after the encapsulation).

    Raises:
        CdrDecodeError: fewer than 12 bytes, or an encapsulation that is not plain CDR.
    """
    if len(data) < 12:
        raise CdrDecodeError(f'serialized message of {len(data)} bytes is too short for a stamp')
    kind = data[1]
    if data[0] != 0 or kind not in (0, 1):
        raise CdrDecodeError(f'unknown CDR encapsulation {bytes(data[:2]).hex()}')
    sec, nsec = (_STAMP_LE if kind == 1 else _STAMP_BE).unpack_from(data, 4)
    return sec * NS_PER_S + nsec


class JointStateData(NamedTuple):
    """A decoded ``sensor_msgs/JointState`` (stamp in integer ns)."""

    t_ns: int
    frame_id: str
    name: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


def read_joint_state(data) -> JointStateData:
    """Decode a serialized ``sensor_msgs/JointState``.

    Raises:
        CdrDecodeError: the bytes are not one (truncated, bad encapsulation, bad string).
    """
    r = CdrReader(data, 'sensor_msgs/JointState')
    t_ns = r.stamp_ns()
    frame_id = r.string()
    names = tuple(r.string() for _ in range(r.count(5)))  # each string >= 5 bytes
    return JointStateData(t_ns, frame_id, names, r.doubles(), r.doubles(), r.doubles())


class ImageData(NamedTuple):
    """A decoded ``sensor_msgs/Image``; ``data`` is a view into the serialized bytes."""

    t_ns: int
    frame_id: str
    height: int
    width: int
    encoding: str
    is_bigendian: int
    step: int
    data: memoryview


def read_image(data) -> ImageData:
    """Decode a serialized ``sensor_msgs/Image`` (the pixels are not copied).

    Raises:
        CdrDecodeError: the bytes are not one (truncated, bad encapsulation, bad string).
    """
    r = CdrReader(data, 'sensor_msgs/Image')
    t_ns = r.stamp_ns()
    frame_id = r.string()
    height, width = r.u32(), r.u32()
    encoding = r.string()
    is_bigendian = r.u8()
    step = r.u32()
    return ImageData(t_ns, frame_id, height, width, encoding, is_bigendian, step, r.octets())
