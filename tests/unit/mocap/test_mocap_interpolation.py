"""Cubic Hermite interpolation between the 1 ms states, against analytic motions.

Documented bounds (``ssm_mocap.core.emulator``): ``h**4 / 384 * max|p''''|`` for smooth
motion (3.3e-13 m on the circle at 2 m/s, R = 0.5 m; linear interpolation: 1.0e-6 m) and
``h**2 / 16 * max|p''|`` when the acceleration jumps.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from mocap_motion import RADIUS, SPEED, circle_run, circle_state, markers_of, quiet, run, truth_at
from ssm_common.facts import Axles
from ssm_mocap.core import MocapEmulator, MocapParams
from ssm_mocap.core.emulator import hermite, marker_kinematics

H = 1e-3  # state spacing [s]


def test_hermite_is_exact_at_the_ends_and_for_cubics():
    p0, v0, p1, v1 = (np.array([a]) for a in (1.0, -2.0, 0.5, 3.0))
    assert hermite(p0, v0, p1, v1, H, 0.0)[0] == 1.0
    assert hermite(p0, v0, p1, v1, H, 1.0)[0] == 0.5
    f = np.polynomial.Polynomial([0.3, -1.0, 2.0, 5.0])   # a cubic in t [s]
    df = f.deriv()
    h = 0.2
    for s in np.linspace(0.0, 1.0, 11):
        got = hermite(np.array([f(0)]), np.array([df(0)]), np.array([f(h)]), np.array([df(h)]), h, s)
        assert got[0] == pytest.approx(f(s * h), abs=1e-14)


def test_marker_velocity_is_the_derivative_of_its_position():
    offsets = np.array([[0.075, 0.0, 0.05], [-0.15, 0.0, 0.05]])
    state = circle_state(0.37)
    _, v = marker_kinematics(offsets, *state)
    d = 1e-6
    ahead, _ = marker_kinematics(offsets, *circle_state(0.37 + d))
    behind, _ = marker_kinematics(offsets, *circle_state(0.37 - d))
    assert np.allclose(v, (ahead - behind) / (2 * d), atol=1e-7)


def test_circle_at_2_m_s_is_reproduced_far_below_the_bound():
    params = quiet()
    samples = circle_run(params, 3001)                        # 3 s: more than 3 laps of the circle
    error = np.abs(np.array([s.truth for s in samples]) - truth_at(samples, params))
    omega = SPEED / RADIUS
    arm = math.hypot(RADIUS, params.vehicle.l_r)              # the rear marker's radius
    bound = H**4 / 384 * arm * omega**4                       # 3.6e-13 m
    linear = H**2 / 8 * arm * omega**2                        # 1.1e-6 m
    assert bound < 1e-12 and linear > 1e-6
    assert error.max() < 1e-11                               # bound plus float rounding
    assert error.max() < 1e-4 * linear


def _corner_state(t: float, tau: float = 0.0122) -> tuple[float, ...]:
    """Straight along x at SPEED, entering the circle of radius RADIUS at tau [s].

    tau lies in the state interval [12, 13] ms that holds the sample t_3 = 12.5 ms.
    """
    if t < tau:
        return (SPEED * t, 0.0, 0.0, SPEED, 0.0, 0.0)
    theta = SPEED / RADIUS * (t - tau)
    c, s = math.cos(theta), math.sin(theta)
    return (SPEED * tau + RADIUS * s, RADIUS - RADIUS * c, theta, SPEED * c, SPEED * s, SPEED / RADIUS)


def test_acceleration_jump_stays_within_h2_over_16():
    # Markers at the CG: the acceleration jumps from 0 to v**2 / R = 8 m/s**2 at tau, while
    # the velocity stays continuous (a yaw rate step would move offset markers abruptly).
    params = quiet(MocapParams(vehicle=Axles(l_f=0.0, l_r=0.0)))
    samples = run(MocapEmulator(params), (k * 1_000_000 for k in range(40)), _corner_state)
    truth = np.array([markers_of(_corner_state(s.n / 240), params) for s in samples])
    error = np.abs(np.array([s.truth for s in samples]) - truth).max()
    bound = H**2 / 16 * SPEED**2 / RADIUS                     # 5.0e-7 m
    assert error <= bound
    assert error > 1e-3 * bound                               # the jump is seen: not trivially 0
