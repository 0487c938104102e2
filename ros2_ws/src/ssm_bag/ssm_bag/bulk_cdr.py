"""Decode a whole topic of fixed-layout CDR messages at once, as numpy columns.

ssm-sim's publishers (``ssm_common.raw_cdr``, ``odom_cdr``) write every message of a topic
with the same frame ids, joint names and array lengths, so all messages of a topic have one
size and their float64 fields sit at the same offsets. The first message is walked with
``raw_cdr.CdrReader`` to find those offsets; then every row must equal the first one in every
byte that is not a stamp or float data (frame ids, names, counts, padding) and be little
endian. If so, the floats are one ``view('<f8')`` of the (N, size) byte array: the same
IEEE values rosbags' per-message deserialisation gives, for a 20 s run about 20000 times
fewer Python steps. If not (another publisher, varying names or padding), the functions
return None and ``ssm_bag.arrays`` deserialises message by message as before.
"""
from __future__ import annotations

import numpy as np

from ssm_common.raw_cdr import CdrDecodeError, CdrReader

#: (offset in the message [B], number of float64) of each float array of the first message
Spans = list[tuple[int, int]]


def _floats(r: CdrReader, n: int, spans: Spans) -> int:
    """Step over ``n`` float64 at 8-byte alignment, noting the span; return its offset."""
    if n:
        r.take('d', 8, 8)  # aligns, reads the first
        at = r.pos - 8
        r.skip(8 * (n - 1))
        if r.pos > len(r.data):
            raise r.error('float array runs past the end')
        spans.append((at, n))
        return at
    return r.pos


def _columns(rows: np.ndarray, spans: Spans) -> list[np.ndarray] | None:
    """The float64 arrays (N, count) of ``spans`` if every row has the first row's layout."""
    if rows is None or rows.ndim != 2 or len(rows) == 0 or rows.shape[1] < 12:
        return None
    if rows[0, 0] != 0 or rows[0, 1] != 1:  # little-endian plain CDR only
        return None
    fixed = np.ones(rows.shape[1], bool)
    fixed[4:12] = False  # header stamp
    for at, n in spans:
        fixed[at:at + 8 * n] = False
    if not np.array_equal(rows[:, fixed], np.broadcast_to(rows[0, fixed],
                                                           (len(rows), int(fixed.sum())))):
        return None
    return [np.ascontiguousarray(rows[:, at:at + 8 * n]).view('<f8') for at, n in spans]


def odometry(rows: np.ndarray | None) -> np.ndarray | None:
    """(N, 9) x, y, qx, qy, qz, qw, twist linear x, y, angular z of ``nav_msgs/Odometry``."""
    if rows is None or len(rows) == 0:
        return None
    spans: Spans = []
    try:
        r = CdrReader(rows[0].tobytes(), 'nav_msgs/Odometry')
        r.stamp_ns()
        r.skip_string()
        r.skip_string()
        _floats(r, 7, spans)   # pose.pose
        _floats(r, 36, spans)  # pose.covariance
        _floats(r, 6, spans)   # twist.twist
        _floats(r, 36, spans)  # twist.covariance
    except CdrDecodeError:
        return None
    if r.pos != rows.shape[1] and r.pos + 8 <= rows.shape[1]:
        return None  # more than trailing padding: not the layout walked
    cols = _columns(rows, spans)
    if cols is None:
        return None
    pose, twist = cols[0], cols[2]
    return np.column_stack([pose[:, 0], pose[:, 1], pose[:, 3], pose[:, 4], pose[:, 5],
                            pose[:, 6], twist[:, 0], twist[:, 1], twist[:, 5]])


def joint_state(rows: np.ndarray | None
                ) -> tuple[list[str], list[np.ndarray | None]] | None:
    """Names and (N, len(names)) position, velocity, effort arrays of ``sensor_msgs/
    JointState`` (None for an empty array), or None when the layout is not fixed or an
    array's length is neither 0 nor the number of names."""
    if rows is None or len(rows) == 0:
        return None
    spans: Spans = []
    kinds: list[int | None] = []
    try:
        r = CdrReader(rows[0].tobytes(), 'sensor_msgs/JointState')
        r.stamp_ns()
        r.skip_string()
        names = [r.string() for _ in range(r.count(5))]
        for _ in range(3):
            n = r.count(8)
            if n not in (0, len(names)):
                return None
            kinds.append(len(spans) if n else None)
            _floats(r, n, spans)
    except CdrDecodeError:
        return None
    if len(set(names)) != len(names) or (r.pos != rows.shape[1] and r.pos + 8 <= rows.shape[1]):
        return None
    cols = _columns(rows, spans)
    if cols is None:
        return None
    return names, [None if k is None else cols[k] for k in kinds]


def pose_positions(rows: np.ndarray | None, count: int) -> np.ndarray | None:
    """(N, count, 3) positions of the first ``count`` poses of ``geometry_msgs/PoseArray``,
    or None when the layout is not fixed or a message has fewer poses."""
    if rows is None or len(rows) == 0:
        return None
    spans: Spans = []
    try:
        r = CdrReader(rows[0].tobytes(), 'geometry_msgs/PoseArray')
        r.stamp_ns()
        r.skip_string()
        n = r.count(56)
        _floats(r, 7 * n, spans)
    except CdrDecodeError:
        return None
    if n < count or (r.pos != rows.shape[1] and r.pos + 8 <= rows.shape[1]):
        return None
    cols = _columns(rows, spans)
    if cols is None:
        return None
    return cols[0].reshape(len(rows), n, 7)[:, :count, :3]
