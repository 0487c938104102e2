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
  shows (the tight_curve scenario). A car steered at the front too (``controller.front_ratio``
  > 0: the front-steer and four-wheel-steer SSMs of docs/PHYSICS.md section 12) has no such
  closed form for any pair of ratios; there the check solves the no-slip steady state of the
  law itself (:func:`steady_angles`: the sensor at the arm's tip on the circle, the turn centre
  where the wheel normals cross) and compares its front, rear and arm angles with the limits
  (front: the smaller of controller.front_steer_limit and
  vehicle_sim.front_steer_servo.max_angle).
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


def steady_angles(front_ratio: float, rear_ratio: float, wheelbase: float, arm: float,
                  radius: float) -> tuple[float, float, float] | None:
    """``(phi, delta_f, delta_r)`` [rad] of the no-slip steady state on a circle of
    ``radius`` [m] under ``delta = ratio x phi``, the arm of length ``arm`` [m] pivoting at the
    front axle; None when no arm angle up to pi/2 puts the sensor on the circle.

    Body frame at the rear axle: turn centre ``(-C_y tan delta_r, C_y)``, ``C_y = W /
    (tan delta_f - tan delta_r)``; the sensor ``(W + l cos phi, l sin phi)`` is at ``radius``
    from it (docs/PHYSICS.md 12.1). Bisection: the distance falls from infinity (straight) as
    phi grows while the wheels stay below 90 degrees."""
    top = math.pi / 2
    for k in (front_ratio, rear_ratio):
        if k:
            top = min(top, 0.999 * (math.pi / 2) / abs(k))

    def gap(phi: float) -> float:
        cy = wheelbase / (math.tan(front_ratio * phi) - math.tan(rear_ratio * phi))
        cx = -cy * math.tan(rear_ratio * phi)
        return math.hypot(wheelbase + arm * math.cos(phi) - cx, arm * math.sin(phi) - cy) - radius

    lo, hi = 1e-6, top
    if not gap(lo) > 0.0 > gap(hi):
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) > 0.0 else (lo, mid)
    phi = 0.5 * (lo + hi)
    return phi, front_ratio * phi, rear_ratio * phi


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
    if ctl.front_ratio:
        _check_front_steered(plant, ctl, cam, kappa, where)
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


def _check_front_steered(plant: Any, ctl: Any, cam: Any, kappa: float, where: str) -> None:
    """check_steering for a car steered at the front (see module docstring)."""
    arm, wheelbase = cam.look_ahead, plant.vehicle.wheelbase
    limits = (min(ctl.arm_limit, plant.arm_servo.max_angle),
              min(ctl.front_steer_limit, plant.front_steer_servo.max_angle),
              min(ctl.steer_limit, plant.steer_servo.max_angle))

    def fits(radius: float) -> tuple[float, float, float] | None:
        angles = steady_angles(ctl.front_ratio, ctl.rear_ratio, wheelbase, arm, radius)
        ok = angles is not None and all(abs(a) <= lim for a, lim in zip(angles, limits))
        return angles if ok else None

    radius = 1.0 / kappa
    if fits(radius) is not None:
        return
    angles = steady_angles(ctl.front_ratio, ctl.rear_ratio, wheelbase, arm, radius)
    lo, hi = radius, 100.0 * radius            # the smallest radius that fits, by bisection
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fits(mid) is None else (lo, mid)
    need = ('no arm angle reaches the tape' if angles is None else
            f'arm {angles[0]:.3f} rad, front steering {angles[1]:.3f} rad and rear steering '
            f'{angles[2]:.3f} rad (the steady state of front_ratio {ctl.front_ratio:g}, rear_ratio '
            f'{ctl.rear_ratio:g}, docs/PHYSICS.md 12)')
    raise CourseCheckError(
        f'{_name(plant.course)}: {where}: radius {radius:.3f} m is tighter than the car can steer '
        f'at arm length camera.look_ahead L = {arm:g} m and wheelbase W = {wheelbase:g} m: it '
        f'needs {need}, the limits are {limits[0]:g} rad of arm, {limits[1]:g} rad of front and '
        f'{limits[2]:g} rad of rear steering (smallest radius {hi:.3f} m); widen the curve or '
        f'change the ratios, the arm length or the limits')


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
