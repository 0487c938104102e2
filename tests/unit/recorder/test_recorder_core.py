"""Recorder core without ROS: parameters, log times, gap counting, progress, report."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from rclpy.serialization import serialize_message

from ssm_common.params import ParameterError, from_flat
import ssm_bag as bag
from ssm_bag.gaps import check_stamps
from ssm_bag.writer import REPORT_NAME
from ssm_recorder.core import RecorderCore, RecorderParams
from ssm_common.topics import TOPICS, expected_count, mocap_stamp

CONFIG = Path(__file__).resolve().parents[3] / 'ros2_ws/src/ssm_recorder/config/recorder.yaml'


def test_params_reject_bad_values():
    with pytest.raises(ParameterError):
        from_flat(RecorderParams, {'compression': 'gzip'})
    with pytest.raises(ParameterError, match='twice'):
        from_flat(RecorderParams, {'topics': ('/clock', '/clock')})
    with pytest.raises(ParameterError, match='not in the topic table'):
        from_flat(RecorderParams, {'topics': ('/ssm/unknown',)})
    p = from_flat(RecorderParams, {'topics': ('/x:std_msgs/msg/String',),
                                   'custom_data': 'l_f=0.08, l_r=0.14'})
    assert p.custom_dict() == {'l_f': '0.08', 'l_r': '0.14'}
    assert p.topic_specs()[0].msgtype == 'std_msgs/msg/String'


def _clock(t_ns):
    from rosgraph_msgs.msg import Clock
    c = Clock()
    c.clock.sec, c.clock.nanosec = divmod(t_ns, 10**9)
    return serialize_message(c)


def test_core_counts_gaps_progress_and_log_times(tmp_path):
    from nav_msgs.msg import Odometry
    from std_msgs.msg import String
    p = from_flat(RecorderParams, {'output_dir': str(tmp_path / 'bag'), 'topics': (
        '/clock', '/ssm/vehicle/odom', '/ssm/controller/state', '/ssm/camera/image_raw')})
    core = RecorderCore(p)
    odom = Odometry()
    progress = []
    for k in range(100):
        t = k * 1_000_000
        r = core.on_message('/clock', _clock(t))
        if r is not None:
            progress.append(r)
        if k not in (40, 41, 42):
            odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(t, 10**9)
            r = core.on_message('/ssm/vehicle/odom', serialize_message(odom))
            if r is not None:
                progress.append(r)
        if k == 55:
            core.on_message('/ssm/controller/state', serialize_message(String(data='lost')))
    # progress = newest step every 1 kHz stream has delivered; the odom hole at 40..42
    # holds it back until odom 43 arrives
    assert progress == [k * 1_000_000 for k in (0, 10, 20, 30, 43, 50, 60, 70, 80, 90)]
    assert core.flush_progress() == 99_000_000 and core.flush_progress() is None
    assert core.counts['/ssm/vehicle/odom'] == 97
    summary = core.close()
    assert '3 missing in 1 gaps' in summary and 'expected 100' in summary
    report = json.loads((tmp_path / 'bag' / REPORT_NAME).read_text())
    odom_r = report['topics']['/ssm/vehicle/odom']
    assert (odom_r['missing'], odom_r['gaps'], odom_r['expected_to_last_clock']) == (3, 1, 100)
    assert odom_r['holes_ns'] == [[39_000_000, 43_000_000]]
    assert report['topics']['/ssm/camera/image_raw']['count'] == 0 and not report['all_ok']
    b = bag.open_bag(tmp_path / 'bag')
    (t_state, msg), = list(b.read('/ssm/controller/state'))
    assert (t_state, msg.data) == (55_000_000, 'lost')  # unstamped: newest /clock


def test_gap_grids():
    mocap = [mocap_stamp(n) for n in range(50) if n != 20]
    g = check_stamps(TOPICS['/ssm/mocap/markers'], mocap)
    assert (g.missing, g.gaps, g.off_grid) == (1, 1, 0)
    g = check_stamps(TOPICS['/ssm/mocap/markers'], [0, 4_166_666, 8_333_333])
    assert g.off_grid == 1  # 4166666 is not round(1e9 / 240) = 4166667
    log = check_stamps(TOPICS['/ssm/controller/log'], [0, 10_000_000, 40_000_000, 35_000_000])
    assert (log.missing, log.out_of_order) == (2, 1)
    assert expected_count(TOPICS['/ssm/mocap/markers'], 0, 1_000_000_000) == 241
    assert expected_count(TOPICS['/ssm/vehicle/odom'], 0, 999_000_000) == 1000


def _odom(t_ns):
    from nav_msgs.msg import Odometry
    odom = Odometry()
    odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(t_ns, 10**9)
    return serialize_message(odom)


def test_report_counts_frames_lost_before_the_first_and_more_than_the_grid(tmp_path):
    # a subscription matched late (its first 30 messages never arrived) and a topic that got
    # every message twice (a second graph on the same DDS domain) are both not ok
    p = from_flat(RecorderParams, {'output_dir': str(tmp_path / 'bag'), 'topics': (
        '/clock', '/ssm/vehicle/odom', '/ssm/vehicle/tyre_state')})
    core = RecorderCore(p)
    for k in range(100):
        t = k * 1_000_000
        core.on_message('/clock', _clock(t))
        if k >= 30:
            core.on_message('/ssm/vehicle/odom', _odom(t))
    summary = core.close()
    report = json.loads((tmp_path / 'bag' / REPORT_NAME).read_text())
    odom = report['topics']['/ssm/vehicle/odom']
    assert (odom['count'], odom['missing_at_start'], odom['expected_to_last_clock']) == (70, 30, 100)
    assert not odom['ok'] and report['topics']['/clock']['ok'] and not report['all_ok']
    assert '30 missing at the start' in summary
    assert report['topics']['/ssm/vehicle/tyre_state']['missing_at_start'] == 100

    p2 = from_flat(RecorderParams, {'output_dir': str(tmp_path / 'bag2'), 'topics': ('/clock',)})
    core2 = RecorderCore(p2)
    for k in range(50):
        core2.on_message('/clock', _clock(k * 1_000_000))
    core2.close()
    assert json.loads((tmp_path / 'bag2' / REPORT_NAME).read_text())['all_ok']
