"""Nodes ``camera`` and ``mocap`` in process (private Context): issue 7 "Bad messages" and
"Clock". Non-finite or huge states, joint states without the arm and stamps that go
backwards are refused and counted (or, for a state outside the capture volume, turned into
lost markers and counted) and the node keeps working; nothing is published before the
first state.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image, JointState

from faults_support import graph, matched, spin_for, spin_until
from ssm_camera.node import CameraNode
from ssm_common import named_values, qos, stamps
from ssm_mocap.node import MARKERS_TOPIC, ODOM_TOPIC, MocapNode

pytestmark = pytest.mark.node
MS = 1_000_000


def _odom(t_ns: int, x=-0.5, y=-0.5, theta=0.0, v=2.0) -> Odometry:
    m = Odometry()
    stamps.to_msg(t_ns, m.header.stamp)
    m.header.frame_id, m.child_frame_id = 'course', 'base_link'
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(theta / 2), math.cos(theta / 2)
    m.twist.twist.linear.x = v
    return m


def _joints(t_ns: int, arm=0.0, names=('camera_arm', 'rear_steer')) -> JointState:
    return named_values.fill(named_values.make(names), t_ns, (arm, 0.0)[:len(names)])


def test_camera_refuses_bad_states_and_keeps_rendering():
    with graph(CameraNode) as (node, driver, ex, stop):
        frames: list[Image] = []
        p_odom = driver.create_publisher(Odometry, '/ssm/vehicle/odom', qos.stream())
        p_js = driver.create_publisher(JointState, '/ssm/vehicle/joint_states', qos.stream())
        sub = driver.create_subscription(Image, '/ssm/camera/image_raw', frames.append, qos.stream())
        spin_until(ex, lambda: matched(p_odom, p_js, sub), 'discovery')
        spin_for(ex, 0.3)
        assert frames == []  # nothing before the first state

        def send(t, odom_kw=None, js_kw=None):
            p_odom.publish(_odom(t, **(odom_kw or {})))
            p_js.publish(_joints(t, **(js_kw or {})))

        send(0)
        spin_until(ex, lambda: len(frames) == 1, 'the first frame')
        bad = [dict(odom_kw=dict(x=math.nan)), dict(odom_kw=dict(y=math.inf)),
               dict(js_kw=dict(arm=-math.inf)), dict(js_kw=dict(names=('rear_steer',)))]
        for k, kw in enumerate(bad, start=1):
            send(k * MS, **kw)
        spin_until(ex, lambda: node.rejected == len(bad), 'the bad states refused')
        send(0)  # older than the last frame: the clock went backwards
        spin_until(ex, lambda: node.rejected >= len(bad) + 1, 'the backwards state refused')
        send(10 * MS, odom_kw=dict(x=1e300, y=-1e300))  # absurd but finite: a frame, no crash
        send(11 * MS)
        spin_until(ex, lambda: len(frames) >= 3, 'frames after the bad input')
        assert [stamps.from_msg(f.header.stamp) for f in frames] == [0, 10 * MS, 11 * MS]
        assert all(len(f.data) == 128 * 128 and f.encoding == 'mono8' for f in frames)
        assert not stop.event.is_set()


def test_mocap_counts_states_outside_the_volume_refuses_bad_ones_and_keeps_going():
    with graph(lambda ctx, stop: MocapNode(context=ctx, stop=stop), '-p', 'seed:=3') as (node, driver, ex, stop):
        markers: list[PoseArray] = []
        pub = driver.create_publisher(Odometry, ODOM_TOPIC, qos.stream())
        sub = driver.create_subscription(PoseArray, MARKERS_TOPIC, markers.append, qos.stream())
        spin_until(ex, lambda: matched(pub, sub), 'discovery')
        spin_for(ex, 0.3)
        assert markers == []
        # 0..19 ms inside, 20..39 ms far outside the capture volume, then bad states
        for k in range(40):
            pub.publish(_odom(k * MS, x=-0.5 if k < 20 else 50.0))
        pub.publish(_odom(40 * MS, theta=math.nan))
        pub.publish(_odom(41 * MS, v=math.inf))
        pub.publish(_odom(5 * MS))  # backwards
        for k in range(42, 60):
            pub.publish(_odom(k * MS))
        spin_until(ex, lambda: node.rejected == 3 and len(markers) == 15, 'samples up to 59 ms')
        pos = np.array([[[p.position.x, p.position.y, p.position.z] for p in m.poses] for m in markers])
        t = np.array([stamps.from_msg(m.header.stamp) for m in markers])
        outside = (t > 20 * MS) & (t < 39 * MS)
        assert np.isnan(pos[outside]).all() and np.isfinite(pos[t < 19 * MS]).all()
        assert np.isfinite(pos[t > 42 * MS]).all()
        assert node.emulator.out_of_volume[0] > 0 and node.emulator.out_of_volume[1] > 0
        assert not stop.event.is_set()
