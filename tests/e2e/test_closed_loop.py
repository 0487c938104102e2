"""End to end: the closed loop drives the oval as the paper's robot does (issue 3 criteria).

Each test runs the whole graph through the launcher (separate processes, lockstep), then
checks the plant's ground truth read back from the bag against the geometry of NOTES.md.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import oval
from graph_runner import run_launcher
from ssm_bag import joint_states, named_scalars, odometry, open_bag
from ssm_vehicle_sim.core.course import Course

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

L_F, L_R = 0.075, 0.15
L = L_F + L_R
COURSE = Course()

# the high-speed checks use the hand-written oval (tests/support/oval.py), not Course
R, XL, XR, YC, LAP = oval.R, oval.XL, oval.XR, oval.YC, oval.LAP
oval_distance, in_curve = oval.distance, oval.in_curve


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
    front_d = oval_distance(front[:, 0], front[:, 1])
    rear_d = oval_distance(rear[:, 0], rear[:, 1])
    assert np.max(np.abs(front_d[settled])) < 0.015
    mid = mid_curve_mask(front) & settled
    assert mid.sum() > 500, 'the run did not reach the middle of a curve'
    js = joint_states(bag)
    arm = np.degrees(js.position['camera_arm'][mid])
    steer = np.degrees(js.position['rear_steer'][mid])
    assert np.all(np.abs(rear_d[mid] - 0.048) <= 0.010), (rear_d[mid].min(), rear_d[mid].max())
    assert np.all(np.abs(arm - 13.0) <= 2.0), (arm.min(), arm.max())
    assert np.all(np.abs(steer + 26.0) <= 3.0), (steer.min(), steer.max())


@pytest.fixture(scope='module')
def high_speed(tmp_path_factory):
    """One recorded high-speed run (3 laps, ~7.7 sim s), read by the tests below."""
    out = tmp_path_factory.mktemp('closed_loop') / 'high'
    res = run_launcher(['--scenario', 'high_speed', '--out', str(out)], timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    assert (out / 'metrics.json').is_file()
    bag = open_bag(out / 'bag')
    t, front, rear = axles(bag)
    # laps without the plant's LapCounter (which ends the run): the front axle's angle seen
    # from the oval's centre (-0.15, 0), unwrapped; one lap is one turn of 2 pi, and the
    # times it passes the start angle again are the lap ends
    turns = oval.turns(front[:, 0], front[:, 1])
    tyres = named_scalars(bag, '/ssm/vehicle/tyre_state')
    return {'t': t, 'front': front, 'rear': rear, 'turns': turns, 'case': tyres['friction_case']}


def test_high_speed_runs_three_laps_counted_independently(high_speed):
    turns = high_speed['turns']
    # the scenario ends once the front axle has completed 3 laps (sim.laps: 3); it stops in
    # the step after the third pass, 1 ms at ~2 m/s is 2 mm, 4.4e-4 of a lap
    assert 3.0 <= turns[-1] < 3.0 + 0.005, turns[-1]
    assert np.all(np.diff(turns) > 0), 'the front axle went backwards'
    # finer: it starts and ends on the bottom straight (y = -0.5 m), where progress along
    # the hand-written oval is x - XL; the end is the step that completes 3 x 4.5416 m, so at
    # most one 1 ms step at <= 2.2 m/s (2.2 mm) past the start. A plant whose lap is 1 cm
    # off ends 1 cm early or late.
    front = high_speed['front']
    assert XL < front[0, 0] < XR and XL < front[-1, 0] < XR and front[-1, 1] < YC
    assert 0.0 <= front[-1, 0] - front[0, 0] < 0.0022 + 0.0003, (front[0], front[-1])


def test_high_speed_lap_times_lie_between_top_speed_and_the_drift_threshold(high_speed):
    t, turns = high_speed['t'], high_speed['turns']
    ends = [t[np.argmax(turns >= k)] for k in (1, 2, 3)]
    lap_s = np.diff([t[0]] + ends) / 1e9
    # lower bound: the paper's top speed 2.2 m/s (NOTES.md: experiment's maximum; the motor
    # parameters are chosen for it) over a lap of 4.5416 m -> 2.064 s. The front axle runs
    # the tape, within a few cm of it, so its path length per lap is the lap length +-1 %.
    assert np.all(lap_s > 0.99 * LAP / 2.2), lap_s
    # upper bound: a run that drifts is above the ~1.3 m/s below which the paper sees no
    # drift (NOTES.md, Data the paper does not give) -> 3.49 s per lap
    assert np.all(lap_s < 1.01 * LAP / 1.3), lap_s


def test_high_speed_front_stays_on_the_course_and_rear_runs_outside(high_speed):
    front, rear = high_speed['front'], high_speed['rear']
    front_d = oval_distance(front[:, 0], front[:, 1])
    rear_d = oval_distance(rear[:, 0], rear[:, 1])
    # Fig. 4(a): the front axle stays on the course. The camera sees the tape ahead of it,
    # so its offset stays a few tape widths at most: RMS within one tape width (0.02 m),
    # never beyond 3 (0.06 m)
    assert np.sqrt(np.mean(front_d ** 2)) < 0.02
    assert np.max(np.abs(front_d)) < 0.06
    # mid-curve (the middle third of each semicircle, by the front axle's angle about the
    # curve's centre): the rear axle runs outside. Without slip it would run on radius
    # sqrt(R^2 + L^2), 0.048 m outside (NOTES.md, Steady cornering oracles); at speed the
    # lateral demand grows with v^2 and the rear slides further out, never in. Upper bound:
    # a body whose sideslip exceeded the tyres' measured range (30 deg, eqs. 8/9) would put
    # the rear at most L sin 30 deg = 0.113 m further out.
    no_slip = math.hypot(R, L) - R
    a_right = np.arctan2(front[:, 0] - XR, -(front[:, 1] - YC))
    a_left = np.arctan2(-(front[:, 0] - XL), front[:, 1] - YC)
    mid = (((front[:, 0] > XR) & (a_right > math.pi / 3) & (a_right < 2 * math.pi / 3))
           | ((front[:, 0] < XL) & (a_left > math.pi / 3) & (a_left < 2 * math.pi / 3)))
    assert mid.sum() > 1000, 'the run did not reach the middle of its curves'
    mean = float(np.mean(rear_d[mid]))
    assert no_slip - 0.005 < mean < no_slip + L * math.sin(math.radians(30)), mean


def test_high_speed_drifts_at_every_curve_entry(high_speed, capsys):
    t, front, turns, case = high_speed['t'], high_speed['front'], high_speed['turns'], high_speed['case']
    starts = np.flatnonzero((case[1:] == 2) & (case[:-1] != 2)) + 1
    s = COURSE.progress(front[:, 0], front[:, 1])
    s1, _s2, s3, _lap = COURSE.segment_bounds()
    where = []
    for i in starts:
        kind, idx = COURSE.segment_at(s[i])
        entry = s1 if idx == 0 else s3
        where.append((t[i] / 1e9, float(s[i]), f'{kind} {idx}', float(s[i] - entry), int(turns[i])))
    with capsys.disabled():
        print('\nhigh_speed drift episodes (t [s], progress [m], segment, metres after curve entry, lap):')
        for row in where:
            print('  %.3f  %.3f  %s  %+.3f  %d' % row)
    # Fig. 4: "a large steering angle at each curve entrance, a brief drift": every one of
    # the 6 curve entries of 3 laps drifts, within 0.5 m (a sixth of the semicircle) after
    # it, nowhere else. The curves are told from the hand-written oval, not from Course.
    entries = set()
    for i, (_, _, seg, after_entry, lap) in zip(starts, where):
        assert in_curve(front[i:i + 1, 0])[0] and seg.startswith('curve'), where
        assert 0.0 <= after_entry < 0.5, where
        entries.add((lap, seg))
    assert len(entries) == 6, (sorted(entries), where)
