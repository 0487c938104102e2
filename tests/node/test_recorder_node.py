"""The recorder node in-process: two topics published from a test node end up in the bag."""
from __future__ import annotations

import json
import time

import pytest

pytestmark = pytest.mark.node

N = 300


def _spin_until(executor, cond, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if cond():
            return True
        executor.spin_once(timeout_sec=0.01)
    return cond()


@pytest.mark.parametrize('kind', ['single_threaded', 'batch'])
def test_recorder_records_clock_and_odom(ros_context, tmp_path, kind):
    # batch: the recorder process's executor (ssm_common.batch_executor), here also running
    # the source node and its (non-raw) progress subscription
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from ssm_common import qos, spin, stamps
    import ssm_bag as bag
    from ssm_recorder.node import RecorderNode

    out = tmp_path / 'bag'
    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output_dir', value=str(out)),
        Parameter('topics', value=['/clock', '/ssm/vehicle/odom', '/ssm/mocap/markers']),
        Parameter('wait_for_publishers', value=False)])
    src = Node('source', context=ros_context)
    clock_pub = src.create_publisher(Clock, '/clock', qos.stream())
    odom_pub = src.create_publisher(Odometry, '/ssm/vehicle/odom', qos.stream())
    progress: list[int] = []
    progress_sub = src.create_subscription(Clock, '/ssm/recorder/progress',
                            lambda m: progress.append(stamps.from_msg(m.clock)), qos.stream())
    ex = spin.make_executor(kind, ros_context)
    ex.add_node(rec)
    ex.add_node(src)
    try:
        assert _spin_until(ex, lambda: clock_pub.get_subscription_count() >= 1
                           and odom_pub.get_subscription_count() >= 1
                           and progress_sub.get_publisher_count() >= 1, 10.0)
        clock, odom = Clock(), Odometry()
        odom.header.frame_id = 'course'
        for k in range(N):
            t = k * 1_000_000
            stamps.to_msg(t, odom.header.stamp)
            odom.pose.pose.position.x = 0.001 * k
            odom_pub.publish(odom)
            stamps.to_msg(t, clock.clock)
            clock_pub.publish(clock)
            ex.spin_once(timeout_sec=0)
        assert _spin_until(ex, lambda: rec.core.counts['/clock'] == N
                           and rec.core.counts['/ssm/vehicle/odom'] == N
                           and progress and progress[-1] == (N - 1) * 1_000_000, 20.0), \
            (rec.core.counts, progress[-3:])
    finally:
        summary = rec.close()
        ex.shutdown()
        rec.destroy_node()
        src.destroy_node()

    # every 10 steps, plus wall-timer flushes in between (the last one reports step N-1)
    assert progress == sorted(set(progress))
    assert set(progress) >= {k * 1_000_000 for k in range(0, N, 10)}
    assert '/ssm/mocap/markers' in summary and 'no gaps' in summary
    report = json.loads((out / 'recording_report.json').read_text())
    assert report['topics']['/ssm/vehicle/odom']['count'] == N
    assert report['topics']['/ssm/vehicle/odom']['missing'] == 0
    assert report['topics']['/ssm/mocap/markers']['count'] == 0  # never published: tolerated
    b = bag.open_bag(out)
    assert b.counts() == {'/clock': N, '/ssm/vehicle/odom': N, '/ssm/mocap/markers': 0}
    od = bag.odometry(b)
    assert od.t_ns.tolist() == [k * 1_000_000 for k in range(N)]
    assert od.x == pytest.approx([0.001 * k for k in range(N)])


def test_progress_waits_until_every_recorded_stream_has_a_publisher(ros_context, tmp_path):
    # DDS matches endpoints asynchronously: progress reported before the camera's publisher
    # matched would let a lockstep plant run past the frames the recorder never got
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image

    from ssm_common import qos, stamps
    from ssm_recorder.node import RecorderNode

    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path / 'bag')),
        Parameter('topics', value=['/clock', '/ssm/camera/image_raw'])])
    src = Node('source', context=ros_context)
    clock_pub = src.create_publisher(Clock, '/clock', qos.stream())
    progress: list[int] = []
    progress_sub = src.create_subscription(Clock, '/ssm/recorder/progress',
                                           lambda m: progress.append(stamps.from_msg(m.clock)),
                                           qos.stream())
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(rec)
    ex.add_node(src)
    try:
        assert _spin_until(ex, lambda: clock_pub.get_subscription_count() >= 1
                           and progress_sub.get_publisher_count() >= 1, 10.0)
        clock = Clock()
        for k in range(25):
            stamps.to_msg(k * 1_000_000, clock.clock)
            clock_pub.publish(clock)
        assert _spin_until(ex, lambda: rec.core.counts['/clock'] == 25, 10.0)
        _spin_until(ex, lambda: bool(progress), 0.5)  # several flush periods
        assert progress == [] and not rec.all_matched()
        image_pub = src.create_publisher(Image, '/ssm/camera/image_raw', qos.stream())
        assert _spin_until(ex, lambda: progress and progress[-1] == 24_000_000, 10.0), progress
        assert image_pub.get_subscription_count() == 1 and rec.all_matched()
    finally:
        rec.close()
        ex.shutdown()
        rec.destroy_node()
        src.destroy_node()
