"""End to end: the closed loop drives the oval as the paper's robot does (issue 3 criteria).

Each test runs the whole graph through the launcher (separate processes, lockstep), then
checks the plant's ground truth read back from the bag against the geometry of NOTES.md.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from graph_runner import run_launcher
from ssm_bag import joint_states, named_scalars, odometry, open_bag
from ssm_vehicle_sim.core.course import Course, LapCounter

pytestmark = pytest.mark.e2e

L_F, L_R = 0.075, 0.15
COURSE = Course()


def axles(bag):
    od = odometry(bag)
    c, s = np.cos(od.theta), np.sin(od.theta)
    front = np.stack([od.x + L_F * c, od.y + L_F * s], axis=1)
    rear = np.stack([od.x - L_R * c, od.y - L_R * s], axis=1)
    return od.t_ns, front, rear


def mid_curve_mask(front: np.ndarray) -> np.ndarray:
    """Front axle in the middle third of either semicircle (by progress)."""
    s = COURSE.progress(front[:, 0], front[:, 1])
    s1, s2, s3, lap = COURSE.segment_bounds()
    third = (s2 - s1) / 3
    return ((s > s1 + third) & (s < s2 - third)) | ((s > s3 + third) & (s < lap - third))


def test_low_speed_geometry_matches_the_ssm_oracles(tmp_path):
    out = tmp_path / 'low'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '5.0', '--out', str(out), '--no-analysis'])
    assert res.returncode == 0, res.stderr[-3000:]
    bag = open_bag(out / 'bag')
    t, front, rear = axles(bag)
    settled = t >= 500_000_000
    front_d = COURSE.signed_distance(front[:, 0], front[:, 1])
    rear_d = COURSE.signed_distance(rear[:, 0], rear[:, 1])
    assert np.max(np.abs(front_d[settled])) < 0.015
    mid = mid_curve_mask(front) & settled
    assert mid.sum() > 500, 'the run did not reach the middle of a curve'
    js = joint_states(bag)
    arm = np.degrees(js.position['camera_arm'][mid])
    steer = np.degrees(js.position['rear_steer'][mid])
    assert np.all(np.abs(rear_d[mid] - 0.048) <= 0.010), (rear_d[mid].min(), rear_d[mid].max())
    assert np.all(np.abs(arm - 13.0) <= 2.0), (arm.min(), arm.max())
    assert np.all(np.abs(steer + 26.0) <= 3.0), (steer.min(), steer.max())


def test_high_speed_three_laps_stay_on_the_tape_and_drift_at_curve_entries(tmp_path, capsys):
    out = tmp_path / 'high'
    res = run_launcher(['--scenario', 'high_speed', '--out', str(out)], timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert (out / 'metrics.json').is_file()
    bag = open_bag(out / 'bag')
    t, front, _ = axles(bag)
    laps = LapCounter(COURSE)
    for x, y in front:
        laps.update(COURSE.progress(x, y))
    assert laps.laps == 3  # the scenario ends after 3 laps of the front axle
    front_d = COURSE.signed_distance(front[:, 0], front[:, 1])
    assert np.max(np.abs(front_d)) < 0.06
    # where the friction model drifted: from the tyre state in the bag, independent of metrics
    tyres = named_scalars(bag, '/ssm/vehicle/tyre_state')
    case = tyres['friction_case']
    starts = np.flatnonzero((case[1:] == 2) & (case[:-1] != 2)) + 1
    where = []
    s1, s2, s3, lap = COURSE.segment_bounds()
    for i in starts:
        s = COURSE.progress(front[i, 0], front[i, 1])
        kind, idx = COURSE.segment_at(s)
        entry = s1 if idx == 0 else s3
        where.append((t[i] / 1e9, s, f'{kind} {idx}', s - entry))
    with capsys.disabled():
        print('\nhigh_speed drift episodes (t [s], progress [m], segment, metres after curve entry):')
        for row in where:
            print('  %.3f  %.3f  %s  %+.3f' % row)
    # the physics decides whether and where; what it decided must be at curve entries
    for _, _, seg, after_entry in where:
        assert seg.startswith('curve') and 0.0 <= after_entry < 0.5, where
    assert math.isfinite(front_d.max())
