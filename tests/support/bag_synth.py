"""Synthetic ssm-sim bags with known ground truth, for the ssm_tools tests.

The "vehicle" drives its front axle exactly along the course centreline at constant speed
``v`` from the start point A, heading along the centreline tangent at the front axle. Then
the front axle's distance to the centreline is 0 everywhere and, in mid-curve, the rear axle
runs on radius sqrt(R^2 + L^2): offset sqrt(R^2 + L^2) - R outside. A drift episode (friction
case 2 for ``drift_steps`` then case 3 for ``slip_steps``) is injected at step ``drift_k``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from geometry_msgs.msg import Pose, PoseArray
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message as _rclpy_serialize
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from ssm_common import named_values, stamps
from ssm_bag.writer import BagWriter, deserialize, typestore
from ssm_common.topics import TOPICS, mocap_stamp
from ssm_vehicle_sim.core.course import Course

L_F, L_R = 0.075, 0.15


def serialize_message(msg) -> bytes:
    """Canonical CDR of an rclpy message, so that a synthetic bag is the same file every run.

    rclpy's ``serialize_message`` leaves padding bytes uninitialised (they vary from run to
    run); rosbags' re-serialisation writes zeros there. The fuzz tests over these bags rely
    on it: with ``derandomize`` they are reproducible only if their input file is.
    """
    cls = type(msg)
    typename = f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'
    return bytes(typestore().serialize_cdr(deserialize(_rclpy_serialize(msg), typename),
                                           typename))
TYRE = ('front_slip_angle', 'rear_slip_angle', 'front_lateral_force', 'rear_lateral_force',
        'rear_friction_force', 'drive_force', 'front_axle_speed', 'rear_axle_speed',
        'friction_case', 'drive_enabled')
LOG = ('steer_target', 'steer_measured', 'steer_error', 'arm_angle', 'arm_target',
       'tape_offset_px', 'tape_bearing', 'detection_quality', 'tape_lost')


@dataclass
class Synth:
    """Parameters of a synthetic run (times in steps of 1 ms)."""

    steps: int = 5000
    v: float = 2.0                   # front axle speed [m/s]
    drift_k: int = 1000
    drift_steps: int = 18
    slip_steps: int = 40
    drop_odom: tuple[int, ...] = (3000, 3001)   # steps whose odom message is left out
    occlude_every: int = 50          # every n-th mocap sample has the rear marker NaN
    custom: dict[str, str] = field(default_factory=lambda: {'l_f': str(L_F), 'l_r': str(L_R)})
    # front axle held this far outside the centreline [m] (along the outward normal, right
    # of the direction of travel) on the straights and in the curves: a known tracking error
    front_offset: tuple[float, float] = (0.0, 0.0)

    def front_pose(self, t_s: float) -> tuple[float, float, float, float]:
        """Front axle x, y [m], heading [rad], yaw rate [rad/s] at time ``t_s``."""
        course = Course()
        s = self.v * t_s
        x, y, h = course.pose_at(s)
        omega = self.v * course.curvature_at(s)
        off = self.front_offset[1 if omega else 0]
        return x + off * math.sin(h), y - off * math.cos(h), h, omega


def write_synth_bag(bag_dir: Path, syn: Synth | None = None, **writer_kw) -> Synth:
    """Write a synthetic bag (clock, odom, joints, tyre state, log, state, markers).

    The same arguments give the same bytes on every run (canonical CDR, chunks by size).
    """
    syn = syn or Synth()
    # chunks closed by size only: the writer's wall-clock age limit would make the file
    # depend on how fast this machine wrote it
    writer_kw.setdefault('max_chunk_age_s', math.inf)
    w = BagWriter(bag_dir, custom_data=syn.custom, **writer_kw)
    rec = {n: w.add_topic(TOPICS[n]) for n in (
        '/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
        '/ssm/controller/log', '/ssm/controller/state', '/ssm/mocap/markers')}
    clock, odom, state = Clock(), Odometry(), String(data='tracking')
    odom.header.frame_id, odom.child_frame_id = 'course', 'base_link'
    joints = named_values.make(['camera_arm', 'rear_steer'])
    tyre = named_values.make(TYRE)
    log = named_values.make(LOG)
    pa = PoseArray()
    pa.header.frame_id = 'mocap'
    pa.poses = [Pose(), Pose()]
    w.write(rec['/ssm/controller/state'], 0, serialize_message(state))
    n_mocap = 0
    for k in range(syn.steps):
        t = k * 1_000_000
        x, y, h, om = syn.front_pose(k * 1e-3)
        curve = om != 0.0
        stamps.to_msg(t, clock.clock)
        w.write(rec['/clock'], t, serialize_message(clock))
        if k not in syn.drop_odom:
            stamps.to_msg(t, odom.header.stamp)
            p = odom.pose.pose
            p.position.x, p.position.y = x - L_F * math.cos(h), y - L_F * math.sin(h)
            p.orientation.z, p.orientation.w = math.sin(h / 2), math.cos(h / 2)
            odom.twist.twist.linear.x, odom.twist.twist.linear.y = syn.v, -om * L_F
            odom.twist.twist.angular.z = om
            w.write(rec['/ssm/vehicle/odom'], t, serialize_message(odom))
        steer = -0.4 if curve else 0.0
        named_values.fill(joints, t, [0.2 if curve else 0.0, steer])
        w.write(rec['/ssm/vehicle/joint_states'], t, serialize_message(joints))
        d = k - syn.drift_k
        case = 2 if 0 <= d < syn.drift_steps else 3 if 0 <= d < syn.drift_steps + syn.slip_steps else 1
        rear_slip = 0.3 if case != 1 else 0.01
        named_values.fill(tyre, t, [0.02, rear_slip, 0.0, 0.0, 0.0, 1.0, syn.v, syn.v, case, 1])
        w.write(rec['/ssm/vehicle/tyre_state'], t, serialize_message(tyre))
        if k % 10 == 0:
            named_values.fill(log, t, [steer + 0.01, steer, 0.01, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
            w.write(rec['/ssm/controller/log'], t, serialize_message(log))
        while mocap_stamp(n_mocap) <= t:
            tm = mocap_stamp(n_mocap)
            fx, fy, fh, _ = syn.front_pose(tm * 1e-9)
            stamps.to_msg(tm, pa.header.stamp)
            pa.poses[0].position.x, pa.poses[0].position.y = fx, fy
            rx, ry = fx - (L_F + L_R) * math.cos(fh), fy - (L_F + L_R) * math.sin(fh)
            if syn.occlude_every and n_mocap % syn.occlude_every == 7:
                rx = ry = float('nan')
            pa.poses[1].position.x, pa.poses[1].position.y = rx, ry
            w.write(rec['/ssm/mocap/markers'], tm, serialize_message(pa))
            n_mocap += 1
    w.close()
    return syn


def rear_offset_expected(course: Course = Course()) -> float:
    """Rear-axle offset [m] in mid-curve when the heading follows the front axle's tangent."""
    return math.hypot(course.radius, L_F + L_R) - course.radius


def messages_in(bag_dir: Path) -> dict[str, list[tuple[int, bytes]]]:
    """All (log time, data) per topic of an intact bag, via the mcap library directly."""
    from mcap.reader import make_reader
    out: dict[str, list[tuple[int, bytes]]] = {}
    mcap = next(bag_dir.glob('*.mcap'))
    with mcap.open('rb') as f:
        for _, ch, m in make_reader(f).iter_messages(log_time_order=False):
            out.setdefault(ch.topic, []).append((m.log_time, bytes(m.data)))
    return out
