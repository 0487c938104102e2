"""The stability criterion and the sweep metrics on synthetic trajectories with known answers."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ssm_analysis.run import Run
from ssm_bag.arrays import Odometry
from ssm_sweep.criterion import Stability, arm_settling, evaluate
from ssm_vehicle_sim.core.course import Course

L_F, L_R, V = 0.075, 0.15, 2.0
COURSE = Course()


def synthetic(offset, laps: float = 2.5, dt: float = 1e-3):
    """A run whose front axle drives the centreline at V [m/s], displaced outward by
    ``offset(s_total)`` [m], heading along the centreline. Returns (Run, progress)."""
    n = int(laps * COURSE.lap_length / V / dt)
    t_ns = np.arange(n, dtype=np.int64) * round(dt * 1e9)
    s_tot = V * t_ns * 1e-9
    x = np.empty(n)
    y = np.empty(n)
    th = np.empty(n)
    for i, s in enumerate(s_tot):
        px, py, h = COURSE.pose_at(s)
        d = offset(s)
        fx, fy = px + d * math.sin(h), py - d * math.cos(h)   # outward: right of travel
        x[i], y[i], th[i] = fx - L_F * math.cos(h), fy - L_F * math.sin(h), h
    th = np.unwrap(th)
    zero = np.zeros(n)
    od = Odometry(t_ns, x, y, th, zero + V, zero, V * np.cos(th), V * np.sin(th), zero)
    tyre = {'t_ns': t_ns, 'front_slip_angle': zero + 0.01, 'rear_slip_angle': zero - 0.02,
            'friction_case': zero + 1}
    run = Run('synthetic', Path('synthetic'), COURSE, L_F, L_R, od, None, tyre, None, None,
              {}, int(t_ns[-1]))
    return run, s_tot


def _bump(center: float, height: float, width: float = 0.2):
    return lambda s: height * math.exp(-((s - center) / width) ** 2)


def _evaluate(run, **kw):
    n = len(run.odom.t_ns)
    return evaluate(run, kw.pop('stability', Stability()), arm=np.zeros(n), steer=np.zeros(n),
                    look_ahead=0.225, **kw)


def test_an_error_in_the_first_lap_is_left_out_and_one_after_it_counts():
    lap = COURSE.lap_length
    early, _ = synthetic(_bump(0.5 * lap, 0.08))
    r = _evaluate(early)
    assert r['status'] == 'stable' and r['stable'] is True
    assert r['front_max_window'] == pytest.approx(0.0, abs=1e-6)
    assert r['laps_completed'] == 2
    assert r['lap_time_mean_s'] == pytest.approx(lap / V, abs=2e-3)
    late, _ = synthetic(_bump(1.5 * lap, 0.08))
    r = _evaluate(late)
    assert r['status'] == 'unstable' and r['stable'] is False
    assert r['front_max_window'] == pytest.approx(0.08, abs=1e-4)
    # the same run passes a looser threshold, and counts every lap with skip_laps 0
    assert _evaluate(late, stability=Stability(max_front_error=0.09))['status'] == 'stable'
    assert _evaluate(early, stability=Stability(skip_laps=0))['status'] == 'unstable'


def test_straight_and_curve_errors_are_told_apart():
    lap = COURSE.lap_length
    s1, s2, _s3, _ = COURSE.segment_bounds()
    mid_straight = lap + 0.5 * s1
    mid_curve = lap + 0.5 * (s1 + s2)
    run, _ = synthetic(lambda s: _bump(mid_straight, 0.01, 0.05)(s) + _bump(mid_curve, 0.03, 0.05)(s))
    r = _evaluate(run)
    assert r['front_max_straight'] == pytest.approx(0.01, abs=2e-4)
    assert r['front_max_curve'] == pytest.approx(0.03, abs=2e-4)
    assert r['front_slip_peak'] == pytest.approx(0.01) and r['rear_slip_peak'] == pytest.approx(0.02)
    # heading along the front axle's tangent: the rear axle, l_f + l_r behind on that
    # tangent, runs sqrt(R^2 + b^2) - R outside the R = 0.5 m curve
    r = _evaluate(synthetic(lambda s: 0.0)[0])
    expected = math.sqrt(0.5 ** 2 + (L_F + L_R) ** 2) - 0.5
    assert r['rear_offset_mid_curve'] == pytest.approx(expected, abs=1e-6)


def test_a_decided_status_is_kept_and_a_short_run_is_an_error():
    run, _ = synthetic(lambda s: 0.0)
    r = _evaluate(run, ended='lost_tape', message='tape lost at t = 1.000 s')
    assert r['status'] == 'lost_tape' and r['message'] == 'tape lost at t = 1.000 s'
    short, _ = synthetic(lambda s: 0.0, laps=0.5)
    r = _evaluate(short)
    assert r['status'] == 'error' and 'lengthen duration or laps' in r['message']


def test_arm_settling_time_after_each_curve_exit():
    """arm = A exp(-(t - t_exit) / tau) on each straight: settles after tau ln(A / band)."""
    run, s_tot = synthetic(lambda s: 0.0, laps=2.2)
    s1, s2, s3, lap = COURSE.segment_bounds()
    t = run.odom.t_ns * 1e-9
    arm = np.zeros(len(t))
    a0, tau, band = 0.2, 0.02, 0.02
    exits = [k * lap + s2 for k in range(3)] + [(k + 1) * lap for k in range(2)]
    for e in exits:
        te = e / V
        on = (t >= te) & (t < te + (s1 - 0.225) / V)
        arm[on] = a0 * np.exp(-(t[on] - te) / tau)
    worst, unsettled = arm_settling(run, arm, 0.225, band)
    assert unsettled == 0
    assert worst == pytest.approx(tau * math.log(a0 / band), abs=2e-3)
    # a band the arm never reaches within the straight: every complete window unsettled
    worst, unsettled = arm_settling(run, arm + 0.05, 0.225, band)
    assert worst is None and unsettled >= 3
