"""Ground truth for detection tests: where the tape centreline crosses the reference row.

The reference (centre) row v = cy sees the floor line at distance L along the arm; the true
tape offset is the projection of that line's crossing with the course centreline.
"""
from __future__ import annotations

import math

import numpy as np

from ssm_camera.core.camera import CameraModel
from ssm_vehicle_sim.core.course import Course


def centre_row_truth(course: Course, model: CameraModel, pose_t: tuple[float, float, float, float],
                     half_span: float = 0.2) -> tuple[float, float] | None:
    """(offset_px, bearing [rad]) of the centreline point on the reference row's floor line.

    Searches the line L along the arm within +-``half_span`` [m] sideways for the crossing
    nearest the arm; None when the centreline does not cross it there.
    """
    pose = model.pose_from(*pose_t)
    a = np.array([math.cos(pose.heading), math.sin(pose.heading)])
    n = np.array([-a[1], a[0]])                      # left of the arm
    base = np.array([pose.pan_x, pose.pan_y]) + model.look_ahead * a
    ts = np.linspace(-half_span, half_span, 4001)
    pts = base + ts[:, None] * n
    d = np.asarray(course.signed_distance(pts[:, 0], pts[:, 1]))
    idx = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    if idx.size == 0:
        return None
    i = int(idx[np.argmin(np.abs(ts[idx]))])
    lo, hi = ts[i], ts[i + 1]
    for _ in range(60):                              # bisection on the signed distance
        mid = 0.5 * (lo + hi)
        pm = base + mid * n
        if np.sign(course.signed_distance(pm[0], pm[1])) == np.sign(d[i]):
            lo = mid
        else:
            hi = mid
    t = 0.5 * (lo + hi)
    point = base + t * n
    u, v, ok = model.project(np.array([[point[0], point[1], 0.0]]), pose)
    assert ok[0] and abs(v[0] - model.intrinsics.cy) < 1e-6
    return float(u[0] - model.intrinsics.cx), math.atan2(t, model.look_ahead)
