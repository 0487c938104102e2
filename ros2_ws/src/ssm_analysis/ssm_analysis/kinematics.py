"""Axle positions and speeds from the plant's CG state and from mocap markers.

Rigid body in the plane: front axle ``F = CG + l_f h``, rear axle ``R = CG - l_r h`` with
``h = (cos theta, sin theta)``; body-frame velocities ``v_F = (u, v + omega l_f)``,
``v_R = (u, v - omega l_r)`` for CG body velocity ``(u, v)`` [m/s] and yaw rate omega [rad/s].
"""
from __future__ import annotations

import numpy as np

from ssm_bag.arrays import Odometry
from ssm_vehicle_sim.core.course import Course


def axle_positions(od: Odometry, l_f: float, l_r: float) -> tuple[np.ndarray, np.ndarray]:
    """Front and rear axle centres (N, 2) [m] in the course frame."""
    h = np.stack([np.cos(od.theta), np.sin(od.theta)], axis=1)
    cg = np.stack([od.x, od.y], axis=1)
    return cg + l_f * h, cg - l_r * h


def axle_speeds(od: Odometry, l_f: float, l_r: float) -> tuple[np.ndarray, np.ndarray]:
    """Speeds [m/s] of the front and rear axle centres."""
    return (np.hypot(od.v_forward, od.v_left + od.omega * l_f),
            np.hypot(od.v_forward, od.v_left - od.omega * l_r))


def marker_speed(t_ns: np.ndarray, p: np.ndarray, half_window: int = 2,
                 max_span_s: float = 0.025) -> np.ndarray:
    """Speed [m/s] of a marker track (N, 3) [m] by central differences over visible samples.

    Occluded (NaN) samples are skipped: sample i's speed uses the visible samples
    ``half_window`` places before and after it among the visible ones, provided they span at
    most ``max_span_s``; otherwise (long occlusion, track ends) the speed is NaN. Occluded
    samples themselves get NaN.
    """
    out = np.full(len(t_ns), np.nan)
    ok = np.flatnonzero(np.isfinite(p).all(axis=1))
    if len(ok) < 2:
        return out
    t = t_ns[ok].astype(float) * 1e-9
    q = p[ok, :2]
    n = len(ok)
    idx = np.arange(n)
    lo = np.clip(idx - half_window, 0, n - 1)
    hi = np.clip(idx + half_window, 0, n - 1)
    dt = t[hi] - t[lo]
    good = (dt > 0) & (dt <= max_span_s)
    v = np.full(n, np.nan)
    v[good] = np.hypot(*(q[hi[good]] - q[lo[good]]).T) / dt[good]
    out[ok] = v
    return out


def segments(course: Course, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per progress value [m]: is-curve (bool) and segment index (0 or 1 of its kind)."""
    s1, s2, s3, lap = course.segment_bounds()
    s = np.mod(s, lap)
    curve = ((s >= s1) & (s < s2)) | (s >= s3)
    index = np.where(s < s2, 0, 1)
    return curve, index


def mid_curve(course: Course, s: np.ndarray, frac: float = 1.0 / 3.0) -> np.ndarray:
    """True where progress [m] lies in the middle ``frac`` of either curve (by arc length)."""
    s1, s2, s3, lap = course.segment_bounds()
    arc = s2 - s1
    s = np.mod(s, lap)
    a, b = 0.5 * (1.0 - frac) * arc, 0.5 * (1.0 + frac) * arc
    return ((s >= s1 + a) & (s <= s1 + b)) | ((s >= s3 + a) & (s <= s3 + b))
