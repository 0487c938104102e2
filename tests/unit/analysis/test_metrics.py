"""Metrics of a synthetic run with known trajectories equal the known values."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_analysis import metrics
from ssm_analysis.kinematics import marker_speed
from ssm_analysis.run import load_run
from ssm_vehicle_sim.core.course import Course
from bag_synth import Synth, rear_offset_expected, write_synth_bag


@pytest.fixture(scope='module')
def synth_run(tmp_path_factory):
    d = tmp_path_factory.mktemp('metrics') / 'bag'
    syn = write_synth_bag(d, Synth(steps=5000, v=2.0, drift_k=1000, drift_steps=18,
                                   slip_steps=40, drop_odom=(3000, 3001)))
    return syn, load_run(d)


def test_laps_tracking_drift_counts(synth_run):
    syn, run = synth_run
    m = metrics.compute(run)
    lap_time = Course().lap_length / syn.v
    assert m['overall']['laps_completed'] == 2
    assert [lap['lap_time_s'] for lap in m['laps'][:2]] == pytest.approx([lap_time] * 2, abs=2e-3)
    assert m['laps'][2]['complete'] is False
    o = m['overall']
    # the front axle is on the centreline (zero offset); the offset oracle is the next test
    assert o['front_max'] < 1e-9
    assert o['rear_offset_mid_curve_mean'] == pytest.approx(rear_offset_expected(), abs=1e-6)
    assert o['rear_slip_peak'] == pytest.approx(0.3) and o['front_slip_peak'] == pytest.approx(0.02)
    (ep,) = m['drift_episodes']
    assert ep['start_ns'] == 1_000_000_000
    assert ep['duration_s'] == pytest.approx(0.058, abs=1e-12)
    assert (ep['drift_s'], ep['slip_s']) == (pytest.approx(0.018), pytest.approx(0.040))
    assert ep['progress_m'] == pytest.approx(2.0 * 1.0 - 0.0, abs=2e-3)  # s = v t
    assert ep['segment'] == Course().segment_at(2.0)[0] + f' {Course().segment_at(2.0)[1]}'
    assert ep['lap'] == 1 and m['laps'][0]['drift_count'] == 1 and m['laps'][1]['drift_count'] == 0
    c = m['counts']
    assert c['/ssm/vehicle/odom'] == {'received': 4998, 'expected': 5000, 'missing_gaps': 2,
                                      'gaps': 1, 'out_of_order': 0, 'off_grid': 0,
                                      'missing_total': 2}
    assert c['/ssm/mocap/markers']['expected'] == math.floor(4.999 * 240) + 1
    assert c['/ssm/mocap/markers']['missing_total'] == 0
    assert c['/ssm/controller/log']['expected'] == 500 and c['/clock']['missing_total'] == 0
    assert m['mocap']['front_speed_mean'] == pytest.approx(syn.v, rel=2e-3)


def test_tracking_errors_are_the_offsets_put_into_the_bag(tmp_path):
    """Independent oracle: the synthetic front axle runs 4 mm outside on the straights and
    10 mm inside in the curves (chosen here, not computed by the code under test). Then the
    RMS and max per segment kind are those numbers, and in mid-curve the rear axle, L behind
    a front axle on radius R - 0.01 with the heading along the tangent, runs on radius
    sqrt((R - 0.01)^2 + L^2): offset sqrt(0.49^2 + 0.225^2) - 0.5 = 0.03919 m."""
    d = tmp_path / 'bag'
    write_synth_bag(d, Synth(steps=2400, drop_odom=(), drift_k=10**6, front_offset=(0.004, -0.010)))
    o = metrics.compute(load_run(d))['overall']
    assert o['front_rms_straight'] == pytest.approx(0.004, abs=1e-9)
    assert o['front_max_straight'] == pytest.approx(0.004, abs=1e-9)
    assert o['front_rms_curve'] == pytest.approx(0.010, abs=1e-9)
    assert o['front_max'] == pytest.approx(0.010, abs=1e-9)
    # whole run: 1.4 m of straights and pi x 0.5 m of curves per lap at 2 m/s: by time share
    straight, curve = 0.7, math.pi * 0.5
    n_s = n_c = 0.0
    for k in range(2400):                        # 4.8 m driven: which kind each sample is in
        s = (2.0 * k * 1e-3) % (2 * straight + 2 * curve)
        in_curve = straight <= s < straight + curve or 2 * straight + curve <= s
        n_c += in_curve
        n_s += not in_curve
    want = math.sqrt((n_s * 0.004 ** 2 + n_c * 0.010 ** 2) / (n_s + n_c))
    assert o['front_rms'] == pytest.approx(want, abs=1e-6)
    assert o['rear_offset_mid_curve_mean'] == pytest.approx(math.hypot(0.49, 0.225) - 0.5, abs=1e-6)


def test_marker_speed_bridges_occlusions():
    t = (np.arange(200) * 1e9 / 240).round().astype(np.int64)
    p = np.stack([1.5 * t * 1e-9, np.zeros(200), np.zeros(200)], axis=1)
    p[[10, 11, 50]] = np.nan
    p[100:120] = np.nan  # 83 ms occlusion: too long to bridge
    v = marker_speed(t, p)
    assert np.isnan(v[[10, 11, 50]]).all()
    assert v[12] == pytest.approx(1.5) and v[49] == pytest.approx(1.5)
    assert np.isnan(v[99]) and np.isnan(v[120]) and v[125] == pytest.approx(1.5)
