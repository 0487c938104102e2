"""python -m ssm_analysis.tyre_figure: limits read from a bag, bad input refused with exit 2."""
from __future__ import annotations

import math

import pytest
from nav_msgs.msg import Odometry

from ssm_analysis import tyre_figure
from ssm_bag.writer import BagWriter
from ssm_common import named_values, stamps
from ssm_common.topics import TOPICS
from bag_synth import Synth, serialize_message, write_synth_bag

CHANNELS = ('front_slip_angle', 'rear_slip_angle', 'front_lateral_force', 'rear_lateral_force',
            'rear_friction_force', 'drive_force', 'front_axle_speed', 'rear_axle_speed',
            'friction_case', 'drive_enabled', 'front_normal_load', 'rear_normal_load',
            'front_friction_limit', 'rear_friction_limit')


def _bag(path, steps=200, over=(50, 51, 52)):
    """Straight run at 1 m/s; rear lateral force 5 N against a 4 N limit at steps ``over``
    (1 N elsewhere), front 2 N against 18 N; loads 9 and 4.5 N."""
    w = BagWriter(path)
    odom_t, tyre_t = w.add_topic(TOPICS['/ssm/vehicle/odom']), w.add_topic(TOPICS['/ssm/vehicle/tyre_state'])
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'course', 'base_link'
    tyre = named_values.make(CHANNELS)
    for k in range(steps):
        t = k * 1_000_000
        stamps.to_msg(t, odom.header.stamp)
        odom.pose.pose.position.x, odom.pose.pose.orientation.w = -0.5 + 1e-3 * k, 1.0
        w.write(odom_t, t, serialize_message(odom))
        rear = 5.0 if k in over else 1.0
        named_values.fill(tyre, t, [0.01, math.radians(3.0), 2.0, -rear, 0.0, 0.3, 1.0, 1.0, 1, 1,
                                    9.0, 4.5, 18.0, 4.0])
        w.write(tyre_t, t, serialize_message(tyre))
    w.close()


def test_summary_counts_the_steps_above_the_limit(tmp_path):
    _bag(tmp_path / 'bag')
    run = tyre_figure.load_run(tmp_path / 'bag')
    s = tyre_figure.summary(run)
    assert s['rear_max_ratio'] == pytest.approx(1.25)
    assert s['rear_steps_over_limit'] == 3
    assert s['rear_max_over_0.9W'] == pytest.approx(5.0 / (0.9 * 4.5))
    assert s['front_max_ratio'] == pytest.approx(2.0 / 18.0) and s['front_steps_over_limit'] == 0
    assert s['rear_peak_slip_deg'] == pytest.approx(3.0)
    out = tmp_path / 'fig.png'
    assert tyre_figure.main([str(tmp_path / 'bag'), '--out', str(out)]) == 0
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_a_bag_without_the_limit_channels_is_refused(tmp_path, capsys):
    write_synth_bag(tmp_path / 'old' / 'bag', Synth(steps=300, drop_odom=()))
    assert tyre_figure.main([str(tmp_path / 'old'), '--out', str(tmp_path / 'x.png')]) == 2
    err = capsys.readouterr().err
    assert 'front_normal_load' in err and 'rear_friction_limit' in err and 'issue 14' in err
    assert not (tmp_path / 'x.png').exists()


def test_a_missing_bag_is_refused(tmp_path, capsys):
    assert tyre_figure.main([str(tmp_path / 'nothing'), '--out', str(tmp_path / 'x.png')]) == 2
    assert 'error:' in capsys.readouterr().err
