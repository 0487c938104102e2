"""Node ``mocap`` in process (private Context) and as a process (exit codes, signals)."""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from ssm_common import qos, stamps
from ssm_mocap.core import MocapEmulator, MocapParams, samples_up_to
from ssm_mocap.core.export import HEADER_LINES
from ssm_mocap.node import MARKERS_TOPIC, ODOM_TOPIC, PROGRESS_TOPIC, MocapNode

pytestmark = pytest.mark.node

N_STATES = 100
SLIP = 0.2  # [rad] heading minus direction of travel: gives the twist a lateral component


def state(k: int) -> tuple[float, ...]:
    """Course-frame CG state (x, y, theta, vx, vy, omega) at step k: the circle, with slip."""
    omega = 4.0
    phi = omega * k / 1000
    return (-0.5 + 0.5 * math.sin(phi), -0.5 * math.cos(phi), phi + SLIP,
            2.0 * math.cos(phi), 2.0 * math.sin(phi), omega)


def odometry(t_ns: int, s: tuple[float, ...]) -> Odometry:
    """The plant's message for state ``s``: pose in course, twist in base_link."""
    x, y, theta, vx, vy, omega = s
    msg = Odometry()
    stamps.to_msg(t_ns, msg.header.stamp)
    msg.header.frame_id, msg.child_frame_id = 'course', 'base_link'
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(theta / 2), math.cos(theta / 2)
    c, sn = math.cos(theta), math.sin(theta)
    msg.twist.twist.linear.x = c * vx + sn * vy
    msg.twist.twist.linear.y = -sn * vx + c * vy
    msg.twist.twist.angular.z = omega
    return msg


def spin_until(executor, condition, what: str, limit_s: float = 20.0) -> None:
    """Spin until ``condition()``; fail (not hang) after ``limit_s`` wall seconds."""
    end = time.monotonic() + limit_s
    while not condition():
        assert time.monotonic() < end, f'gave up waiting for {what}'
        executor.spin_once(timeout_sec=0.05)


def test_markers_and_progress_from_odometry(ros_context, tmp_path):
    export = tmp_path / 'capture.tsv'
    overrides = [Parameter('seed', value=7), Parameter('occlusion_probability', value=0.05),
                 Parameter('export_path', value=str(export))]
    node = MocapNode(context=ros_context, parameter_overrides=overrides)
    driver = rclpy.create_node('mocap_test_driver', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        executor.add_node(node)
        executor.add_node(driver)
        markers: list[PoseArray] = []
        progress: list[Clock] = []
        pub = driver.create_publisher(Odometry, ODOM_TOPIC, qos.stream())
        sub_m = driver.create_subscription(PoseArray, MARKERS_TOPIC, markers.append, qos.stream())
        sub_p = driver.create_subscription(Clock, PROGRESS_TOPIC, progress.append, qos.stream(100))
        spin_until(executor, lambda: pub.get_subscription_count() > 0 and sub_m.get_publisher_count() > 0
                   and sub_p.get_publisher_count() > 0, 'the node to match the test endpoints')
        for k in range(N_STATES):
            pub.publish(odometry(k * 1_000_000, state(k)))
            if k == 30:
                pub.publish(odometry(k * 1_000_000, state(k)))            # repeated stamp
            if k == 60:
                pub.publish(odometry(k * 1_000_000 - 500_000, state(k)))  # backwards
            if k == 70:
                broken = odometry(70_500_000, state(k))
                broken.twist.twist.angular.z = math.nan
                pub.publish(broken)                                      # NaN yaw rate
        n_samples = samples_up_to((N_STATES - 1) * 1_000_000)
        last_ns = (N_STATES - 1) * 1_000_000
        spin_until(executor, lambda: len(markers) == n_samples and node.rejected == 3
                   and bool(progress) and stamps.from_msg(progress[-1].clock) == last_ns, f'{n_samples} marker samples and progress up to the last state')
        node.close()
    finally:
        executor.shutdown()
        driver.destroy_node()
        node.destroy_node()

    params = replace(MocapParams(), seed=7, occlusion_probability=0.05, export_path=str(export))
    assert node.params == params
    reference = MocapEmulator(params)
    expected = [s for k in range(N_STATES) for s in reference.feed(k * 1_000_000, *state(k))]
    assert n_samples == 24 == len(expected)
    got = np.array([[[p.position.x, p.position.y, p.position.z] for p in m.poses] for m in markers])
    want = np.array([s.positions for s in expected])
    assert np.isnan(want).any() and not np.isnan(want).all()
    assert np.array_equal(np.isnan(got), np.isnan(want))
    assert np.allclose(got, want, rtol=0.0, atol=1e-12, equal_nan=True)
    for n, m in enumerate(markers):
        assert stamps.from_msg(m.header.stamp) == (n * 1_000_000_000 + 120) // 240
        assert m.header.frame_id == 'mocap' and len(m.poses) == 2
        for p in m.poses:
            assert (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w) == (0, 0, 0, 1)
    reported = [stamps.from_msg(c.clock) for c in progress]
    assert reported == sorted(set(reported)), 'progress must only move forward'
    # every 10th accepted state is reported; the timer flush may add others in between
    assert set(k * 1_000_000 for k in range(9, N_STATES, 10)) <= set(reported)
    lines = export.read_text().splitlines()
    assert len(lines) == HEADER_LINES + n_samples
    assert lines[0].split('\t')[1].strip() == str(n_samples)


def _start(*ros_args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, '-m', 'ssm_mocap.node', '--ros-args', *ros_args],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ))


@pytest.mark.parametrize('ros_args, name', [
    (('-p', 'noise_limit:=0.5'), 'noise_limit'),
    (('-p', 'volume_min:=[0.0, 0.0, 0.0]', '-p', 'volume_max:=[1.0, 1.0, 0.0]'), 'volume_min/volume_max'),
    (('-p', 'executor:=fast'), 'executor'),
])
def test_bad_parameter_exits_2_with_one_line(ros_args, name):
    proc = _start(*ros_args)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 2, out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) == 1, out
    assert lines[0].startswith(f'[mocap] parameter error: {name}')


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_the_node_cleanly(signum):
    proc = _start()
    try:
        seen = []
        for line in proc.stdout:
            seen.append(line)
            if 'ProReflex emulation' in line:
                break
        assert any('ProReflex emulation' in line for line in seen), ''.join(seen)
        proc.send_signal(signum)
        rest, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest
    assert '0 samples' in rest
