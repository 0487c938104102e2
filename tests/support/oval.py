"""The paper's oval written out by hand (NOTES.md, Geometry), as an oracle apart from Course.

Bottom straight on y = -0.5 m from x = -0.5 m to 0.2 m, semicircle centres (-0.5, 0) m and
(0.2, 0) m, radius 0.5 m, driven counter-clockwise; lap 2 x 0.7 + 2 pi x 0.5 = 4.5416 m.
End-to-end tests hold the plant's trajectory to this, so a wrong Course (which the plant,
the camera and the metrics share) cannot agree with itself there.
"""
from __future__ import annotations

import math

import numpy as np

R, XL, XR, YC = 0.5, -0.5, 0.2, 0.0      # [m]
LAP = 2 * 0.7 + 2 * math.pi * R            # [m]
L_F, L_R = 0.075, 0.15                     # [m] Table 1


def distance(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Signed distance [m] to the centreline, > 0 outside the loop."""
    return np.where(x < XL, np.hypot(x - XL, y - YC) - R,
                    np.where(x > XR, np.hypot(x - XR, y - YC) - R, np.abs(y - YC) - R))


def in_curve(x: np.ndarray) -> np.ndarray:
    """True beyond either semicircle's centre line (x < -0.5 m or x > 0.2 m)."""
    return (x < XL) | (x > XR)


def turns(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Turns [1] about the oval's centre (-0.15, 0) m since the first sample, unwrapped."""
    ang = np.unwrap(np.arctan2(y - YC, x - (XL + XR) / 2))
    return (ang - ang[0]) / (2 * math.pi)


def axles(x, y, theta) -> tuple[np.ndarray, np.ndarray]:
    """Front and rear axle centres (n x 2) [m] from CG x, y [m] and heading [rad]."""
    c, s = np.cos(theta), np.sin(theta)
    return (np.stack([x + L_F * c, y + L_F * s], axis=1), np.stack([x - L_R * c, y - L_R * s], axis=1))
