"""Checks of the course against the other nodes' parameters, before anything starts.

The course is one fact every node follows (plant, camera, analysis, mocap volume), so what
it asks of the car can only be checked where all parameters meet, in the launcher's plan:

* **Steering** (refused): at low speed (no slip) a rear-steered car whose front axle runs on
  a circle of radius R has its instant centre on the front axle's line, so the rear wheels
  need tan(delta) = W / R (W the wheelbase l_f + l_r); and the camera at arm length L on a
  pivot on that circle sees the tape ahead when the arm is turned by phi = asin(L / 2R)
  (the chord of length L makes half its central angle with the tangent, the paper's eq. 2).
  So the tightest curve (kappa_max = 1 / R_min) needs atan(W kappa_max) within the steering
  limit (the smaller of controller.steer_limit and vehicle_sim.steer_servo.max_angle) and
  asin(L kappa_max / 2) within the arm limit (controller.arm_limit,
  vehicle_sim.arm_servo.max_angle); L kappa_max / 2 >= 1 has no arm angle at all. The SSM
  law's own ratio (-2 phi against atan(W / R)) need not match: the front axle settles a few
  millimetres off the tape where they agree. At speed the car needs more (slip), which a run
  shows (the tight_curve scenario).
* **Capture volume** (a warning): a centreline (plus the car's half length) outside the
  mocap's volume_min/volume_max loses the markers there (NaN), as the real cameras would.
* **Bag metadata**: the course goes into the recorder's custom_data (``course.file``, or the
  oval's ``course.*``), so ``scripts/analyze`` draws and measures the same course.
"""
from __future__ import annotations

import math
from typing import Any

from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.params import CourseParams

CAR_REACH = 0.2
"""Largest distance [m] of a marker from the front axle on the tape (the wheelbase and a margin)."""


class CourseCheckError(ValueError):
    """The course asks more of the car than its parameters allow (one line, names the piece)."""


def check_steering(resolved: dict[str, Any]) -> None:
    """Refuse a course with a curve tighter than the SSM can steer (see module docstring)."""
    plant = resolved.get('vehicle_sim')
    ctl = resolved.get('controller')
    cam = resolved.get('camera')
    if plant is None or ctl is None or cam is None:
        return
    kappa, where = plant.course.build().max_curvature()
    if kappa <= 0.0:
        return
    arm = cam.look_ahead
    wheelbase = plant.vehicle.wheelbase
    steer_limit = min(ctl.steer_limit, plant.steer_servo.max_angle)
    arm_limit = min(ctl.arm_limit, plant.arm_servo.max_angle)
    steer = math.atan(wheelbase * kappa)
    half = arm * kappa / 2.0
    phi = math.asin(half) if half < 1.0 else math.inf
    if phi <= arm_limit and steer <= steer_limit:
        return
    r_min = max(wheelbase / math.tan(steer_limit), arm / (2.0 * math.sin(min(arm_limit, math.pi / 2))))
    need = (f'rear steering atan(W / R) = {steer:.3f} rad and arm angle asin(L / 2R) = {phi:.3f} rad'
            if math.isfinite(phi) else f'rear steering {steer:.3f} rad and an arm longer than 2R')
    raise CourseCheckError(
        f'{_name(plant.course)}: {where}: radius {1.0 / kappa:.3f} m is tighter than the car can '
        f'steer at arm length camera.look_ahead L = {arm:g} m and wheelbase W = {wheelbase:g} m: '
        f'it needs {need}, the limits are {steer_limit:g} rad of steering and {arm_limit:g} rad '
        f'of arm (smallest radius {r_min:.3f} m); widen the curve or change the arm length or '
        f'limits')


def volume_warning(resolved: dict[str, Any]) -> str | None:
    """A warning line when the course leaves the mocap capture volume, else None."""
    plant, mocap = resolved.get('vehicle_sim'), resolved.get('mocap')
    if plant is None or mocap is None:
        return None
    x0, y0, x1, y1 = plant.course.build().bounds()
    lo, hi = mocap.volume_min, mocap.volume_max
    if (x0 - CAR_REACH >= lo[0] and x1 + CAR_REACH <= hi[0] and y0 - CAR_REACH >= lo[1]
            and y1 + CAR_REACH <= hi[1]):
        return None
    return (f'warning: {_name(plant.course)} leaves the mocap capture volume x [{lo[0]:g}, '
            f'{hi[0]:g}] m, y [{lo[1]:g}, {hi[1]:g}] m: its centreline spans x [{x0:.3f}, {x1:.3f}] m, '
            f'y [{y0:.3f}, {y1:.3f}] m (+{CAR_REACH:g} m for the car); markers outside are lost (NaN); '
            f'widen mocap.volume_min / volume_max to track them')


def course_facts(course: CourseParams) -> dict[str, str]:
    """The course part of the bag's ``custom_data``: an oval (built in, or a file that is the
    oval) as its five ``course.*`` values, so the oval as a file records the built-in oval's
    bag; any other course as its ``course.file`` (a bundled name, else the absolute path)."""
    built = course.build()
    if isinstance(built, Course):
        return {f'course.{k}': repr(getattr(built, k)) for k in
                ('straight_length', 'radius', 'start_x', 'start_y', 'tape_width')}
    name = course.file
    return {'course.file': name if '/' not in name and not name.endswith(('.yaml', '.yml'))
            else str(course_file.resolve(name))}


def _name(course: CourseParams) -> str:
    return f'course.file {course.file}' if course.file else 'the oval (course.*)'
