"""Closed loop with the ideal SSM: the paper's low-speed geometry, and where drift happens.

The figures behind the calibration of ``friction.drift_trigger_mu`` and
``friction.end_of_slip_angle`` (docs/PHYSICS.md) come from the same harness:
``python -m tests.unit.vehicle_sim.ideal_ssm high_speed low_speed``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from . import ideal_ssm


@pytest.fixture(scope='module')
def low_speed():
    trace, plant = ideal_ssm.run(ideal_ssm.scenario_params('low_speed'), 4.6)   # one lap
    return trace


@pytest.fixture(scope='module')
def high_speed():
    trace, plant = ideal_ssm.run(ideal_ssm.scenario_params('high_speed'), 5.2)  # two laps
    return trace


def test_look_ahead_point_is_one_arm_length_ahead_on_the_centreline():
    course = ideal_ssm.scenario_params('low_speed').course.build()
    for px, py in [(-0.3, -0.49), (0.19, -0.51), (0.6, 0.2), (-0.9, 0.1)]:
        sx, sy = ideal_ssm.look_ahead_point(course, px, py, 0.225)
        assert math.hypot(sx - px, sy - py) == pytest.approx(0.225, abs=1e-9)
        assert abs(course.signed_distance(sx, sy)) < 1e-9
        ahead = (course.progress(sx, sy) - course.progress(px, py)) % course.lap_length
        assert 0.0 < ahead < 0.5


def test_low_speed_geometry_of_the_rear_steering_ssm(low_speed):
    """Front axle on the tape, rear axle 4.8 cm outside mid-curve, arm 13 deg, steer -26 deg."""
    t = low_speed
    settled = t.t >= 0.5
    assert np.max(np.abs(t.front_offset[settled])) < 0.015
    s = ideal_ssm.summary(t)
    assert s['rear_mid_curve_offset_m'] == pytest.approx(0.048, abs=0.01)
    assert s['arm_mid_curve_deg'] == pytest.approx(13.0, abs=1.5)
    assert s['steer_mid_curve_deg'] == pytest.approx(-26.0, abs=3.0)
    assert s['drift_count'] == 0 and np.all(t.case == 1)
    # the rear axle runs faster than the front in curves (it is outside), as in Fig. 8(b)
    s1, s2, _, _ = t.course.segment_bounds()
    mid = settled & (np.abs(t.front_s - 0.5 * (s1 + s2)) < 0.2)
    assert np.all(t.rear_speed[mid] > t.front_speed[mid])


def test_high_speed_drifts_at_curve_entries_only(high_speed):
    t = high_speed
    s1, s2, s3, lap = t.course.segment_bounds()
    entries = ideal_ssm.drift_entries(t)
    assert entries, 'no drift at 2 m/s'
    for _, s, segment in entries:
        start = s1 if segment == 'curve 0' else s3
        assert segment.startswith('curve') and 0.0 <= s - start < 0.5, (s, segment)
    # every curve taken at speed drifted once; the first curve, still in the start
    # transient, drifts a second time 0.21 m after the first (docs/PHYSICS.md section 4)
    in_curve = np.array([t.course.segment_at(float(x))[0] == 'curve' for x in t.front_s])
    passages = int(np.sum(in_curve[1:] & ~in_curve[:-1]))
    assert passages >= 3
    assert len(entries) == passages + 1
    assert [seg for _, _, seg in entries[:2]] == ['curve 0', 'curve 0']
    assert all(e[0] > 1.0 for e in entries[2:])         # later curves: one drift each
    s = ideal_ssm.summary(t)
    assert s['peak_rear_slip_deg'] > 5.0                 # a large slip angle at the drift
    assert 0.01 < s['front_max_dev_m'] < 0.05            # front leaves the tape, stays close
    assert s['min_speed'] < 1.9                          # speeds drop while sliding


def test_high_speed_drift_is_brief(high_speed):
    t = high_speed
    assert 0.0 < np.sum(t.case == 2) * 1e-3 <= 0.019 * len(ideal_ssm.drift_entries(t))
    # a slip lasts until the grip model could hold the rear axle again: about 60 ms
    assert np.sum(t.case == 3) * 1e-3 < 0.08 * len(ideal_ssm.drift_entries(t))


def test_static_friction_never_drifts():
    trace, _ = ideal_ssm.run(ideal_ssm.scenario_params('static_friction'), 1.5)
    assert np.all(trace.case == 1)
