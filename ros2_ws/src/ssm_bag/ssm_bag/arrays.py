"""Typed numpy views of ssm-sim's topics (re-exported by ``ssm_bag``).

Time arrays are int64 nanoseconds (the log time = sim-time stamp); angles in rad, positions
in m, speeds in m/s, in the units of docs/ARCHITECTURE.md's topic table.

Each function decodes the whole topic at once from ``Bag.raw`` with ``ssm_bag.bulk_cdr`` when
its messages have one fixed layout (ssm-sim's own publishers), else message by message with
rosbags (``Bag.messages``); both give the same values bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

import ssm_bag.bulk_cdr as bulk_cdr

if TYPE_CHECKING:
    from ssm_bag.reader import Bag

ODOM = '/ssm/vehicle/odom'
ODOMETRY_TYPE, JOINT_STATE_TYPE = 'nav_msgs/msg/Odometry', 'sensor_msgs/msg/JointState'
POSE_ARRAY_TYPE = 'geometry_msgs/msg/PoseArray'
JOINTS = '/ssm/vehicle/joint_states'
MARKERS = '/ssm/mocap/markers'


def _raw_of(bag: 'Bag', topic: str, msgtype: str):
    """``bag.raw(topic)`` if the topic has type ``msgtype`` (else None: the per-message path
    names the problem)."""
    bag.require(topic)
    return bag.raw(topic) if bag.topics()[topic] == msgtype else None


@dataclass(frozen=True)
class Odometry:
    """Plant ground truth at the CG, frame ``course``.

    Attributes:
        t_ns: stamps [ns]. x, y: CG position [m]. theta: yaw [rad] (unwrapped).
        v_forward, v_left: body-frame velocity of the CG [m/s] (twist in base_link).
        vx, vy: course-frame velocity of the CG [m/s]. omega: yaw rate [rad/s].
    """

    t_ns: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v_forward: np.ndarray
    v_left: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray


def odometry(bag: 'Bag', topic: str = ODOM) -> Odometry:
    """Arrays of ``nav_msgs/Odometry`` (see ``Odometry``)."""
    raw = _raw_of(bag, topic, ODOMETRY_TYPE)
    t = bag.raw(topic).t_ns
    a = None if raw is None else bulk_cdr.odometry(raw.rows())
    if a is None:
        a = _odometry_rows(bag, topic)
    qx, qy, qz, qw = a[:, 2], a[:, 3], a[:, 4], a[:, 5]
    theta = np.unwrap(np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))
    c, s = np.cos(theta), np.sin(theta)
    vf, vl = a[:, 6], a[:, 7]
    return Odometry(t, a[:, 0], a[:, 1], theta, vf, vl, c * vf - s * vl, s * vf + c * vl, a[:, 8])


def _odometry_rows(bag: 'Bag', topic: str) -> np.ndarray:
    """(N, 9) of ``bulk_cdr.odometry``, one rosbags message at a time."""
    _, msgs = bag.messages(topic)
    return np.array([(m.pose.pose.position.x, m.pose.pose.position.y,
                   m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z, m.pose.pose.orientation.w,
                   m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z)
                  for m in msgs], dtype=float).reshape(-1, 9)


@dataclass(frozen=True)
class JointStates:
    """Arrays of a ``sensor_msgs/JointState`` topic by joint name; NaN where absent.

    Attributes:
        t_ns: stamps [ns]. position, velocity, effort: joint name -> array (rad, rad/s, ...).
    """

    t_ns: np.ndarray
    position: dict[str, np.ndarray]
    velocity: dict[str, np.ndarray]
    effort: dict[str, np.ndarray]


def _columns(msgs: list, field: str) -> dict[str, np.ndarray]:
    names: dict[str, None] = {}
    for m in msgs:
        for n in m.name:
            names.setdefault(n, None)
    out = {n: np.full(len(msgs), np.nan) for n in names}
    for i, m in enumerate(msgs):
        values = getattr(m, field)
        for n, v in zip(m.name, values):
            out[n][i] = v
    return out


def _joint_columns(bag: 'Bag', topic: str
                   ) -> tuple[np.ndarray, list[dict[str, np.ndarray]]]:
    """Stamps and the position, velocity, effort columns by joint name of a JointState
    topic (NaN where a message lacks a value)."""
    raw = _raw_of(bag, topic, JOINT_STATE_TYPE)
    bulk = None if raw is None else bulk_cdr.joint_state(raw.rows())
    if raw is None or bulk is None:
        t, msgs = bag.messages(topic)
        return t, [_columns(msgs, f) for f in ('position', 'velocity', 'effort')]
    names, arrays = bulk
    n = len(raw)
    return raw.t_ns, [{name: (np.full(n, np.nan) if a is None else a[:, j].copy())
                       for j, name in enumerate(names)} for a in arrays]


def joint_states(bag: 'Bag', topic: str = JOINTS) -> JointStates:
    """Arrays of a JointState topic (default: the plant's measured joints)."""
    t, (position, velocity, effort) = _joint_columns(bag, topic)
    return JointStates(t, position, velocity, effort)


def named_scalars(bag: 'Bag', topic: str) -> dict[str, np.ndarray]:
    """Channel name -> values of a named-scalar JointState topic (``name[i]``/``position[i]``,
    ``ssm_common.named_values``), plus key ``t_ns`` (stamps [ns]). NaN where a record lacks
    a channel.
    """
    t, (position, _, _) = _joint_columns(bag, topic)
    out = {'t_ns': t}
    out.update(position)
    return out


@dataclass(frozen=True)
class Markers:
    """Mocap samples: stamps [ns], front and rear marker positions (N, 3) [m].

    An occluded marker (or one missing from the message) is NaN in all three coordinates.
    """

    t_ns: np.ndarray
    front: np.ndarray
    rear: np.ndarray

    @property
    def visible(self) -> np.ndarray:
        """(N, 2) bool: front, rear marker seen."""
        return np.stack([np.isfinite(self.front).all(axis=1),
                         np.isfinite(self.rear).all(axis=1)], axis=1)


def markers(bag: 'Bag', topic: str = MARKERS) -> Markers:
    """Arrays of ``geometry_msgs/PoseArray`` markers (poses[0] front, poses[1] rear)."""
    raw = _raw_of(bag, topic, POSE_ARRAY_TYPE)
    xyz = None if raw is None else bulk_cdr.pose_positions(raw.rows(), 2)
    if raw is not None and xyz is not None:  # a marker with any NaN coordinate is occluded
        pts = np.where(np.isfinite(xyz).all(axis=2, keepdims=True), xyz, np.nan)
        return Markers(raw.t_ns, pts[:, 0], pts[:, 1])
    t, msgs = bag.messages(topic)
    pts = np.full((len(msgs), 2, 3), np.nan)
    for i, m in enumerate(msgs):
        for j, p in enumerate(m.poses[:2]):
            xyz = (p.position.x, p.position.y, p.position.z)
            if all(np.isfinite(xyz)):  # a marker with any NaN coordinate is occluded
                pts[i, j] = xyz
    return Markers(t, pts[:, 0], pts[:, 1])
