"""Axle positions and speeds from the plant's CG state and from mocap markers.

Rigid body in the plane: front axle ``F = CG + l_f h``, rear axle ``R = CG - l_r h`` with
``h = (cos theta, sin theta)``; body-frame velocities ``v_F = (u, v + omega l_f)``,
``v_R = (u, v - omega l_r)`` for CG body velocity ``(u, v)`` [m/s] and yaw rate omega [rad/s].
Segments and mid-curve masks read the course's ``segment_table()`` (the oval's four segments
or a course file's), so they hold for any course.
"""
from __future__ import annotations

import numpy as np

from ssm_bag.arrays import Odometry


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


def _segment_index(course, s: np.ndarray) -> tuple[np.ndarray, tuple]:
    """Per progress value [m]: the row of ``course.segment_table()`` it lies in."""
    table = course.segment_table()
    s = np.mod(s, course.lap_length) if course.closed else np.asarray(s)
    starts = np.array([g.start for g in table])
    return np.clip(np.searchsorted(starts, s, side='right') - 1, 0, len(table) - 1), table


def segments(course, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per progress value [m]: is-curve (bool) and segment index (among segments of its kind:
    on the oval 0 or 1)."""
    row, table = _segment_index(course, s)
    curve = np.array([g.kind == 'curve' for g in table])[row]
    index = np.array([g.index for g in table])[row]
    return curve, index


def mid_curve(course, s: np.ndarray, frac: float = 1.0 / 3.0) -> np.ndarray:
    """True where progress [m] lies in the middle ``frac`` of any curve (by arc length)."""
    s = np.mod(s, course.lap_length) if course.closed else np.asarray(s)
    out = np.zeros(np.shape(s), dtype=bool)
    for g in course.segment_table():
        if g.kind == 'curve':
            arc = g.end - g.start
            a, b = g.start + 0.5 * (1.0 - frac) * arc, g.start + 0.5 * (1.0 + frac) * arc
            out |= (s >= a) & (s <= b)
    return out
