"""Physical facts that several nodes need, each declared here once.

The camera arm's length, the camera's height and focal length, and the axle positions are
one fact each, however many nodes use them: the camera renders with them, the controller
inverts its projection with them, the mocap puts its markers at the axles, the plant
integrates with them. Each node's parameter dataclass declares the fact with the factory
below, so name, meaning, unit and range are the same everywhere; ``shared=True`` makes the
launcher give it one value for all of them (set it under ``/**`` in a scenario or with
``--param NAME=VALUE``, no node prefix) and refuse a per-node value. The course
(``course.*``) is the other shared group; its dataclass is ``ssm_vehicle_sim.core.params.
CourseParams``, the course being simulation's business and not the controller's.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ssm_common.params import param


def look_ahead() -> Any:
    """Arm length L [m]: pan axis to where the optical axis meets the floor."""
    return param(0.225, 'distance along the camera arm from the pan axis to where the optical '
                 'axis meets the floor (arm length L; the paper: the wheelbase)', unit='m',
                 low=0.05, high=2.0, shared=True)


def camera_height() -> Any:
    """Height of the camera's optical centre above the floor [m]."""
    return param(0.12, 'height of the camera optical centre above the floor', unit='m',
                 low=0.02, high=1.0, shared=True)


def focal_px() -> Any:
    """Focal length [px] (fx = fy, square pixels)."""
    return param(150.0, 'focal length of the camera in pixels (fx = fy, square pixels; the '
                 'controller uses CameraInfo once it arrives)', unit='px', low=20.0,
                 high=2000.0, shared=True)


def l_f() -> Any:
    """CG to the front axle [m] (Table 1: 0.075)."""
    return param(0.075, 'distance from the CG forward to the front axle P, where the camera arm '
                 'pivots and the front mocap marker sits', unit='m', low=0.0, high=1.0,
                 shared=True)


def l_r() -> Any:
    """CG to the rear axle [m] (Table 1: 0.15)."""
    return param(0.15, 'distance from the CG back to the rear axle Q, where the rear mocap '
                 'marker sits', unit='m', low=0.001, high=1.0, shared=True)


@dataclass(frozen=True)
class FrontAxle:
    """``vehicle.l_f`` for a node that needs only the front axle (the camera's pan axis)."""

    l_f: float = l_f()


@dataclass(frozen=True)
class Axles:
    """``vehicle.l_f`` and ``vehicle.l_r`` (the mocap's markers sit at the axle centres)."""

    l_f: float = l_f()
    l_r: float = l_r()
