"""Closed-loop harness: the plant driven by an *ideal* sensor steering mechanism.

No camera and no image processing: at every 1 ms frame the "sensor" knows exactly where the
centreline is. The arm target ``phi`` points from the front axle P to the centreline point
at arm length L ahead (the intersection, ahead of P, of the circle of radius L around P with
the centreline); the steering target is ``-2 x`` the encoder-measured arm angle (the rear
wheel SSM law, eq. 1 with the sign of the conclusion). Commands pass through a
``CommandSchedule`` with the configured latency, as in the node graph.

Used by the unit tests and, as a script, to produce the calibration figures of
docs/PHYSICS.md::

    source scripts/lib/bootstrap.sh
    python -m tests.unit.vehicle_sim.ideal_ssm high_speed low_speed static_friction --duration 8
    python -m tests.unit.vehicle_sim.ideal_ssm high_speed --sweep 1.0,1.3,1.6,1.8,1.9,2.0,2.1,2.2
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.params import VehicleSimParams, load_params
from ssm_vehicle_sim.core.plant import Command, Plant, PlantOutput
from ssm_vehicle_sim.core.schedule import CommandSchedule

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / 'ros2_ws' / 'src' / 'ssm_vehicle_sim' / 'config'
DEFAULTS_YAML = CONFIG / 'vehicle_sim.yaml'
SCENARIOS = ROOT / 'ros2_ws' / 'src' / 'ssm_bringup' / 'config' / 'scenarios'


def scenario_params(name: str, overrides: Mapping[str, Any] | None = None) -> VehicleSimParams:
    """Defaults file, then ``config/scenarios/<name>.yaml``, then ``overrides``."""
    return load_params([DEFAULTS_YAML, SCENARIOS / f'{name}.yaml'], overrides)


def look_ahead_point(course: Course, px: float, py: float, arm_length: float) -> tuple[float, float]:
    """Centreline point at distance ``arm_length`` [m] from (px, py), ahead in the driving sense."""
    s0 = course.progress(px, py)

    def gap(s: float) -> float:
        cx, cy, _ = course.pose_at(s)
        return math.hypot(cx - px, cy - py) - arm_length

    if gap(s0) >= 0.0:
        raise ValueError(f'front axle ({px:.3f}, {py:.3f}) is more than one arm length from the tape')
    lo, hi = s0, s0 + 0.25 * arm_length
    while gap(hi) < 0.0:
        lo, hi = hi, hi + 0.25 * arm_length
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if gap(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    cx, cy, _ = course.pose_at(0.5 * (lo + hi))
    return cx, cy


def ideal_command(course: Course, out: PlantOutput, arm_length: float, drive: float = 1.0) -> Command:
    """The ideal SSM's command for the frame of ``out``."""
    sx, sy = look_ahead_point(course, out.front_x, out.front_y, arm_length)
    dx, dy = sx - out.front_x, sy - out.front_y
    c, s = math.cos(out.theta), math.sin(out.theta)
    phi = math.atan2(-dx * s + dy * c, dx * c + dy * s)
    return Command(arm_target=phi, steer_target=-2.0 * out.arm_angle, drive=drive)


@dataclass
class Trace:
    """Per-step record of a closed-loop run (numpy arrays after :meth:`finish`)."""

    course: Course
    columns: dict[str, Any] = field(default_factory=dict)

    NAMES = ('t', 'front_s', 'front_offset', 'rear_offset', 'arm', 'steer', 'rear_slip', 'front_slip',
             'case', 'front_speed', 'rear_speed', 'rear_demand', 'front_lateral', 'rear_lateral',
             'front_limit', 'rear_limit', 'front_load', 'rear_load')

    def __post_init__(self) -> None:
        self.columns = {n: [] for n in self.NAMES}

    def add(self, out: PlantOutput, rear_demand: float = math.nan) -> None:
        """Record one step; ``rear_demand`` is |U_r(case 1)| / W_r, the drift trigger's ratio."""
        c, course = self.columns, self.course
        c['t'].append(out.t_ns * 1e-9)
        c['front_s'].append(course.progress(out.front_x, out.front_y))
        c['front_offset'].append(course.signed_distance(out.front_x, out.front_y))
        c['rear_offset'].append(course.signed_distance(out.rear_x, out.rear_y))
        c['arm'].append(out.arm_angle)
        c['steer'].append(out.steer_angle)
        c['rear_slip'].append(out.rear_slip)
        c['front_slip'].append(out.front_slip)
        c['case'].append(out.friction_case)
        c['front_speed'].append(out.front_axle_speed)
        c['rear_speed'].append(out.rear_axle_speed)
        c['rear_demand'].append(rear_demand)
        c['front_lateral'].append(out.front_lateral_force)
        c['rear_lateral'].append(out.rear_lateral_force)
        c['front_limit'].append(out.front_friction_limit)
        c['rear_limit'].append(out.rear_friction_limit)
        c['front_load'].append(out.front_normal_load)
        c['rear_load'].append(out.rear_normal_load)

    def finish(self) -> 'Trace':
        self.columns = {n: np.asarray(v) for n, v in self.columns.items()}
        return self

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__['columns'][name]
        except KeyError:
            raise AttributeError(name) from None


def run(params: VehicleSimParams, duration: float) -> tuple[Trace, Plant]:
    """Drive ``params`` around the course for ``duration`` [s] with the ideal SSM."""
    plant = Plant(params)
    course = params.course.build()
    arm_length = params.vehicle.wheelbase
    schedule = CommandSchedule(params.sim.control_latency_steps)
    trace = Trace(course)
    for k in range(int(round(duration * 1000))):
        out = plant.output()
        grip = plant.dynamics.rear_grip_force(out.rear_slip, plant.friction.grip_mu_f)
        trace.add(out, abs(grip) / params.vehicle.rear_load)
        schedule.add(k, ideal_command(course, out, arm_length))
        plant.step(schedule.command_for_step(k))
    return trace.finish(), plant


def drift_entries(trace: Trace) -> list[tuple[float, float, str]]:
    """``(t [s], front-axle progress s [m], segment)`` where case 2 begins (per 1 ms sample)."""
    case = trace.case
    starts = np.flatnonzero((case[1:] == 2) & (case[:-1] != 2)) + 1
    out = []
    for i in starts:
        kind, index = trace.course.segment_at(float(trace.front_s[i]))
        out.append((float(trace.t[i]), float(trace.front_s[i]), f'{kind} {index}'))
    return out


def summary(trace: Trace, settle: float = 0.5) -> dict[str, float]:
    """Key figures of a run: slips, deviations, mid-curve geometry, drift count."""
    late = trace.t >= settle
    course = trace.course
    s1, s2, s3, lap = course.segment_bounds()
    half = 0.15 * math.pi * course.radius   # +-27 degrees around each curve's middle
    mids = [0.5 * (s1 + s2), 0.5 * (s3 + lap)]
    mid = late & np.any([np.abs(trace.front_s - m) < half for m in mids], axis=0)
    return {
        'peak_rear_slip_deg': math.degrees(float(np.max(np.abs(trace.rear_slip)))),
        'peak_front_slip_deg': math.degrees(float(np.max(np.abs(trace.front_slip)))),
        'front_max_dev_m': float(np.max(np.abs(trace.front_offset[late]))),
        'rear_mid_curve_offset_m': float(np.mean(trace.rear_offset[mid])) if mid.any() else math.nan,
        'arm_mid_curve_deg': math.degrees(float(np.mean(trace.arm[mid]))) if mid.any() else math.nan,
        'steer_mid_curve_deg': math.degrees(float(np.mean(trace.steer[mid]))) if mid.any() else math.nan,
        'peak_rear_demand': float(np.max(trace.rear_demand)),
        'mid_curve_rear_demand': float(np.mean(trace.rear_demand[mid])) if mid.any() else math.nan,
        'min_speed': float(np.min(trace.front_speed)),
        'max_speed': float(np.max(trace.front_speed)),
        'drift_count': len(drift_entries(trace)),
        'time_in_case2_s': float(np.sum(trace.case == 2)) * 1e-3,
        'time_in_case3_s': float(np.sum(trace.case == 3)) * 1e-3,
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('scenarios', nargs='*', default=['high_speed', 'low_speed'])
    ap.add_argument('--duration', type=float, default=6.0, help='simulated seconds per run')
    ap.add_argument('-p', '--param', action='append', default=[], metavar='NAME=VALUE',
                    help='override a parameter, e.g. friction.drift_trigger_mu=1.1')
    ap.add_argument('--sweep', metavar='V1,V2,...',
                    help='instead of the scenarios\' speeds: for each speed V [m/s] start at V '
                         'with the duty whose top speed is V (capped at 1)')
    args = ap.parse_args(argv)
    import yaml
    overrides: dict[str, Any] = {}
    for item in args.param:
        name, _, value = item.partition('=')
        overrides[name] = yaml.safe_load(value)
    runs: list[tuple[str, dict[str, Any]]] = []
    for name in args.scenarios:
        if not args.sweep:
            runs.append((name, overrides))
            continue
        top = scenario_params(name).top_speed(1.0)
        for v in (float(x) for x in args.sweep.split(',')):
            runs.append((name, {**overrides, 'initial.speed': v, 'motor.drive_duty': min(1.0, v / top)}))
    for name, changes in runs:
        trace, _ = run(scenario_params(name, changes), args.duration)
        label = ', '.join(f'{k}={v:g}' if isinstance(v, float) else f'{k}={v}'
                          for k, v in changes.items())
        print(f'== {name} ({args.duration:g} s) {label}')
        for key, value in summary(trace).items():
            print(f'  {key:24s} {value:.4f}' if isinstance(value, float) else f'  {key:24s} {value}')
        for t, s, seg in drift_entries(trace):
            print(f'  drift at t = {t:.3f} s, front axle s = {s:.3f} m ({seg})')


if __name__ == '__main__':
    main()
