"""The ``view`` node in process: its channels are its ``topics`` parameter, which
``scripts/view --topics`` / ``--all-topics`` set; a topic it cannot serve is refused, naming
the allowed ones (``scripts/view`` exits 2 with one line)."""
from __future__ import annotations

import subprocess
import sys

import pytest
import rclpy

from ssm_common.params import ParameterError
from ssm_view.cli import parser, ros_args
from ssm_view.core.params import LAYOUT_TOPICS, VIEWABLE_TOPICS

pytestmark = pytest.mark.node


def _channels(argv: list[str]) -> set[str]:
    """The channels a view node started with ``scripts/view ARGV`` (port 0) advertises."""
    from ssm_view.node import ViewNode
    ctx = rclpy.Context()
    rclpy.init(args=ros_args(parser().parse_args(argv + ['--port', '0'])), context=ctx)
    try:
        node = ViewNode(ctx)
        try:
            assert node.port > 0
            return set(node.channels)
        finally:
            node.close()
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_default_is_the_layouts_topics_and_the_options_choose_others():
    assert _channels([]) == set(LAYOUT_TOPICS)
    assert _channels(['--all-topics']) == set(VIEWABLE_TOPICS)
    assert _channels(['--topics', '/clock', '/ssm/controller/command']) == {
        '/clock', '/ssm/controller/command'}


def test_a_topic_it_cannot_serve_is_refused_naming_the_allowed_ones():
    with pytest.raises(ParameterError, match=r'/ssm/vehicle/odm cannot be served; allowed: /clock'):
        _channels(['--topics', '/ssm/vehicle/odm'])
    res = subprocess.run([sys.executable, '-m', 'ssm_view.cli', '--port', '0', '--topics',
                          '/ssm/vehicle/odm'], capture_output=True, text=True, timeout=60,
                         stdin=subprocess.DEVNULL)
    lines = [line for line in (res.stdout + res.stderr).splitlines() if line.strip()]
    assert res.returncode == 2, (res.returncode, lines)
    assert len(lines) == 1 and 'topics: /ssm/vehicle/odm cannot be served' in lines[0], lines


def test_beside_the_recorder_it_forwards_what_the_recorder_takes(ros_context, tmp_path):
    """``tap``: the recorded topics are forwarded from the recorder's own subscriptions (the
    view subscribes only to what is not recorded), at the recorder's log time, decimated;
    after ``close`` the recorder hands it nothing more."""
    from nav_msgs.msg import Odometry
    from rclpy.parameter import Parameter
    from rclpy.serialization import serialize_message

    from ssm_common import stamps
    from ssm_recorder.node import RecorderNode
    from ssm_view.node import ViewNode

    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path / 'bag')),
        Parameter('topics', value=['/clock', '/ssm/vehicle/odom', '/ssm/camera/camera_info']),
        Parameter('wait_for_publishers', value=False)])
    with pytest.raises(KeyError, match=r'/ssm/vehicle/status is not recorded; recorded: /clock'):
        rec.add_tap('/ssm/vehicle/status', lambda data, t: None)
    view = ViewNode(ros_context, tap=rec, parameter_overrides=[
        Parameter('port', value=0),
        Parameter('topics', value=['/ssm/vehicle/odom', '/ssm/camera/camera_info',
                                   '/ssm/vehicle/status'])])
    try:
        assert sorted(view.tapped) == ['/ssm/camera/camera_info', '/ssm/vehicle/odom']
        own = {s.topic_name for s in view.subscriptions} | \
              {s.topic_name for s in view._sampler.subscriptions}
        assert own == {'/ssm/vehicle/status'}  # not a second reader of a recorded topic
        odom_cb = next(s.callback for s in rec.subscriptions if s.topic_name == '/ssm/vehicle/odom')
        msg = Odometry()
        stamps.to_msg(1_234_000_000, msg.header.stamp)
        data = serialize_message(msg)
        forwarded = []
        rec.add_tap('/ssm/vehicle/odom', lambda d, t: forwarded.append((d, t)))
        odom_cb(data)
        odom_cb(data)  # within 1 / scalar_rate of the first: dropped by the view
        assert forwarded == [(data, 1_234_000_000)] * 2  # every tap gets the log time
        dec = view.decimators['/ssm/vehicle/odom']
        assert (dec.passed, dec.dropped) == (1, 1)
        assert rec.core.counts['/ssm/vehicle/odom'] == 2  # recorded all the same
    finally:
        view.close()
        view.destroy_node()
    odom_cb(data)
    assert (dec.passed, dec.dropped) == (1, 1) and len(forwarded) == 2  # taps removed
    assert rec.core.counts['/ssm/vehicle/odom'] == 3
    rec.close()
    rec.destroy_node()
