"""The stability criterion and the per-point metrics of a sweep, from a run's arrays.

A point's ``status`` (docs/SWEEPS.md):

* ``lost_tape``: the controller declared the tape lost (``lost_timeout`` without tape; the
  car then stops) - decided as it happens, the run ends there;
* ``diverged``: the plant refused the state (non-finite, faster than ``sim.max_speed``) or the
  front axle came farther than ``diverge_distance`` from the centreline - ends the run;
* ``stable`` / ``unstable``: the run reached its end; stable when the front axle's largest
  distance to the centreline over every lap after the first ``skip_laps`` is at most
  ``max_front_error``;
* ``error``: the point raised (message kept), or it ended before the criterion's window began.

Metrics come from ``ssm_analysis.metrics`` (the analysis' own code: lap crossings, tracking
by segment, tyre peaks, drift episodes) on an ``ssm_analysis.run.Run``, plus what the
analysis has no function for: peak arm and steering angles, and the arm's settling after each
curve exit (time until |arm angle| stays within ``settle_band``, on the part of the straight
where the camera's look-ahead point is on the straight too).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ssm_analysis import metrics
from ssm_analysis.kinematics import axle_positions, segments
from ssm_analysis.run import Run
from ssm_common.params import param

STATUSES = ('stable', 'unstable', 'lost_tape', 'diverged', 'error')


@dataclass(frozen=True)
class Stability:
    """Thresholds of the criterion (spec section ``stability``)."""

    max_front_error: float = param(0.05, 'largest front-axle distance to the centreline of a stable '
                                   'point, over every lap after the first skip_laps', unit='m',
                                   low=0.001, high=1.0)
    skip_laps: int = param(1, 'laps left out of the criterion (the start transient)', unit='-',
                           low=0, high=100)
    diverge_distance: float = param(0.5, 'front-axle distance to the centreline that ends the point '
                                    'as diverged', unit='m', low=0.05, high=10.0)
    settle_band: float = param(0.02, '|arm angle| within which the arm counts as settled after a '
                               'curve exit', unit='rad', low=1e-4, high=1.0)


#: the metric columns of results.csv, in order (defined in docs/SWEEPS.md)
METRICS = ('sim_time_s', 'laps_completed', 'lap_time_mean_s', 'front_max_window',
           'front_rms_straight', 'front_max_straight', 'front_rms_curve', 'front_max_curve',
           'rear_offset_mid_curve', 'front_slip_peak', 'rear_slip_peak', 'drift_count',
           'arm_peak', 'steer_peak', 'arm_settle_max_s', 'arm_unsettled')


def window_start_s(crossings: list[float], skip_laps: int, t0_s: float) -> float | None:
    """Start [s] of the criterion window: the end of lap ``skip_laps`` (None: not reached)."""
    if skip_laps == 0:
        return t0_s
    return crossings[skip_laps - 1] if len(crossings) >= skip_laps else None


def arm_settling(run: Run, arm: np.ndarray, look_ahead: float, band: float) -> tuple[float | None, int]:
    """Longest settling time [s] of the arm after a curve exit, and how many exits never
    settled before the look-ahead point reached the next curve.

    ``arm`` [rad] is sampled at the odometry stamps. An exit is where the front axle's
    progress leaves a curve; its window ends where the progress reaches the next curve's
    start minus ``look_ahead`` (there the camera already sees the curve) or the run's end.
    Only complete windows count.
    """
    od = run.odom
    assert od is not None
    front, _ = axle_positions(od, run.l_f, run.l_r)
    s = run.course.progress(front[:, 0], front[:, 1])
    curve, _ = segments(run.course, s)
    s1, _s2, s3, lap = run.course.segment_bounds()
    exits = np.flatnonzero(curve[:-1] & ~curve[1:]) + 1
    t = od.t_ns * 1e-9
    worst: float | None = None
    unsettled = 0
    for i in exits:
        entry = s1 if s[i] < s1 else s3   # the curve this straight leads into
        stop = (entry - look_ahead) % lap
        j = i
        while j + 1 < len(s) and not curve[j + 1] and _before(s[j + 1], s[i], stop, lap):
            j += 1
        if j + 1 >= len(s):
            break  # the run ended inside this window
        out = np.flatnonzero(np.abs(arm[i:j + 1]) > band)
        if len(out) and out[-1] == j - i:
            unsettled += 1
            continue
        settle = t[i + out[-1] + 1] - t[i] if len(out) else 0.0
        worst = settle if worst is None else max(worst, settle)
    return worst, unsettled


def _before(s: float, start: float, stop: float, lap: float) -> bool:
    """Whether progress ``s`` lies between ``start`` and ``stop`` going forward (mod lap)."""
    return (s - start) % lap < (stop - start) % lap


def evaluate(run: Run, stability: Stability, *, arm: np.ndarray, steer: np.ndarray,
             look_ahead: float, ended: str | None = None, message: str = '') -> dict[str, Any]:
    """Status and metrics of one point (see module docstring).

    ``ended`` is ``lost_tape`` or ``diverged`` when the run was stopped for that, else None;
    ``arm``, ``steer`` [rad] are the measured angles at the odometry stamps.
    """
    out: dict[str, Any] = dict.fromkeys(METRICS)
    od = run.odom
    if od is None or len(od.t_ns) < 2:
        out.update(status='error' if ended is None else ended, stable=False,
                   message=message or 'the run produced fewer than two states')
        return out
    m = metrics.compute(run)
    overall = m['overall']
    front, rear = axle_positions(od, run.l_f, run.l_r)
    s_front = run.course.progress(front[:, 0], front[:, 1])
    crossings, _ = metrics.lap_crossings(od.t_ns, s_front, run.course)
    t_s = od.t_ns * 1e-9
    start = window_start_s(crossings, stability.skip_laps, float(t_s[0]))
    if start is not None and start < t_s[-1]:
        sel = t_s >= start
        win = metrics.tracking(run.course, front[sel], rear[sel])
    else:
        sel, win = None, None
    settle, unsettled = arm_settling(run, arm, look_ahead, stability.settle_band)
    out.update({
        'sim_time_s': float(t_s[-1] - t_s[0]),
        'laps_completed': overall['laps_completed'],
        'lap_time_mean_s': overall['lap_time_mean_s'],
        'front_max_window': win['front_max'] if win else None,
        'front_rms_straight': (win or overall)['front_rms_straight'],
        'front_max_straight': (win or overall)['front_max_straight'],
        'front_rms_curve': (win or overall)['front_rms_curve'],
        'front_max_curve': (win or overall)['front_max_curve'],
        'rear_offset_mid_curve': (win or overall)['rear_offset_mid_curve_mean'],
        'front_slip_peak': _abs(overall['front_slip_peak']),
        'rear_slip_peak': _abs(overall['rear_slip_peak']),
        'drift_count': overall['drift_count'],
        'arm_peak': _absmax(arm), 'steer_peak': _absmax(steer),
        'arm_settle_max_s': settle, 'arm_unsettled': unsettled,
    })
    if ended is not None:
        status = ended
    elif win is None or win['front_max'] is None:
        status = 'error'
        message = (f'the run ended before the criterion window (after lap '
                   f'{stability.skip_laps}) began: lengthen duration or laps')
    else:
        status = 'stable' if win['front_max'] <= stability.max_front_error else 'unstable'
    out.update(status=status, stable=status == 'stable', message=message)
    return out


def _abs(x: float | None) -> float | None:
    return None if x is None else abs(x)


def _absmax(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.max(np.abs(x))) if len(x) else None


def finite_or_none(v: Any) -> Any:
    """JSON/CSV-safe value: NaN and inf become None."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v
