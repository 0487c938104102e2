"""Metrics of one run, per lap and overall (written to metrics.json by scripts/analyze).

* Laps: the front axle's course progress fed to ``LapCounter``; lap k ends when the distance
  travelled along the centreline reaches k lap lengths (time interpolated between samples).
* Tracking: front-axle signed distance to the centreline, RMS and max |.|, on straights and
  in curves separately; rear-axle mean signed offset in mid-curve (middle third of each
  curve by the rear axle's own progress; > 0 outside).
* Tyres: peak |slip angle| front and rear; drift episodes = contiguous runs of tyre_state
  friction_case 2 (drift) or 3 (slip), with duration, where they start (progress, segment).
* Counts: messages received per topic versus expected from the sim duration (newest
  /clock): 1 kHz topics N = t_end / 1 ms + 1, mocap floor(t_end * 240 / 1 s) + 1, controller
  log every 10 ms; missing messages from the gap check of the stamps.
* Course: which one (``course.file`` or the oval), closed or open, its length; on an open
  course (a path to a bay) no laps, but how far the front axle got (``progress_reached_m``)
  and where it came to rest (``final_progress_m``, ``final_offset_m`` to the nearest
  centreline point, ``final_beyond_end_m`` past the end line along the last heading).
Segments are the course's own (``segment_table``: the oval's straights and curves, a course
file's lines and arcs), so "straight" and "curve" hold for any course.
All lengths [m], angles [rad], times [s] unless the key ends in ``_ns``.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ssm_analysis.kinematics import axle_positions, axle_speeds, mid_curve, segments
from ssm_analysis.run import Run
from ssm_bag.gaps import check_stamps
from ssm_common.topics import NS_PER_MS, TOPICS, expected_count, spec_for
from ssm_vehicle_sim.core.course import Course, LapCounter
from ssm_vehicle_sim.core.path_course import PathCourse

STEP_S = 1e-3


def lap_crossings(t_ns: np.ndarray, s: np.ndarray, course: Course | PathCourse) -> tuple[list[float], np.ndarray]:
    """Times [s] at which laps 1, 2, ... are completed, and the unwrapped distance [m]."""
    counter = LapCounter(course)
    lap = course.lap_length
    crossings: list[float] = []
    dist = np.empty(len(s))
    prev_d = 0.0
    for i, si in enumerate(s):
        laps = counter.update(float(si))
        d = counter.distance
        dist[i] = d
        while len(crossings) < laps and i > 0:
            target = (len(crossings) + 1) * lap
            frac = (target - prev_d) / (d - prev_d) if d != prev_d else 1.0
            crossings.append((t_ns[i - 1] + frac * (t_ns[i] - t_ns[i - 1])) * 1e-9)
        prev_d = d
    return crossings, dist


def _rms(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x * x))) if len(x) else None


def _absmax(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.max(np.abs(x))) if len(x) else None


def _mean(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.mean(x)) if len(x) else None


def _signed_peak(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(x[np.argmax(np.abs(x))]) if len(x) else None


def tracking(course: Course | PathCourse, front: np.ndarray, rear: np.ndarray) -> dict[str, Any]:
    """Front distance to the centreline (its nearest point) by segment kind, rear offset in
    mid-curve [m]; on an open course only where the nearest point lies between the ends."""
    d_front = course.signed_distance(front[:, 0], front[:, 1])
    d_rear = course.signed_distance(rear[:, 0], rear[:, 1])
    s_front, s_rear = course.progress(front[:, 0], front[:, 1]), course.progress(rear[:, 0], rear[:, 1])
    curve, _ = segments(course, s_front)
    mid = mid_curve(course, s_rear)
    if not course.closed:  # beyond an open end there is no tape to follow: not counted
        d_front = np.where((s_front > 0.0) & (s_front < course.lap_length), d_front, np.nan)
        d_rear = np.where((s_rear > 0.0) & (s_rear < course.lap_length), d_rear, np.nan)
    return {'front_rms_straight': _rms(d_front[~curve]), 'front_max_straight': _absmax(d_front[~curve]),
            'front_rms_curve': _rms(d_front[curve]), 'front_max_curve': _absmax(d_front[curve]),
            'front_rms': _rms(d_front), 'front_max': _absmax(d_front),
            'rear_offset_mid_curve_mean': _mean(d_rear[mid]),
            'rear_offset_max': _absmax(d_rear)}


def drift_episodes(run: Run, t_front_ns: np.ndarray, s_front: np.ndarray,
                   crossings: list[float]) -> list[dict[str, Any]]:
    """Contiguous runs of friction case 2 or 3 in tyre_state, with where they start."""
    if run.tyre is None or 'friction_case' not in run.tyre:
        return []
    t = run.tyre['t_ns']
    case = np.nan_to_num(run.tyre['friction_case']).round().astype(int)
    on = (case == 2) | (case == 3)
    # an episode continues while consecutive samples are both on and 1 step apart
    starts = np.flatnonzero(on & ~np.r_[False, on[:-1] & (np.diff(t) == NS_PER_MS)])
    out = []
    for a in starts:
        b = a
        while b + 1 < len(t) and on[b + 1] and t[b + 1] - t[b] == NS_PER_MS:
            b += 1
        seg = case[a:b + 1]
        t0 = int(t[a])
        s0 = float(np.interp(t0, t_front_ns, s_front)) if len(t_front_ns) else math.nan
        kind, index = run.course.segment_at(s0) if math.isfinite(s0) else ('unknown', -1)
        out.append({'start_s': t0 * 1e-9, 'start_ns': t0, 'duration_s': (b - a + 1) * STEP_S,
                    'drift_s': int(np.sum(seg == 2)) * STEP_S,
                    'slip_s': int(np.sum(seg == 3)) * STEP_S,
                    'progress_m': s0, 'segment': f'{kind} {index}',
                    'lap': int(np.searchsorted(crossings, t0 * 1e-9, side='right')) + 1})
    return out


def counts(run: Run) -> dict[str, Any]:
    """Received vs expected messages per topic, and missing ones from the gap check."""
    out: dict[str, Any] = {}
    end = run.end_ns
    for topic, t in sorted(run.log_times.items()):
        spec = TOPICS.get(topic) or spec_for(topic, 'std_msgs/msg/String')
        g = check_stamps(spec, t)
        exp = None
        if end is not None and spec.grid != 'none':
            phase = int(t[0]) % spec.period_ns if spec.grid == 'period' and len(t) else 0
            exp = expected_count(spec, phase, end)
        out[topic] = {'received': int(len(t)), 'expected': exp,
                      'missing_gaps': g.missing, 'gaps': g.gaps, 'out_of_order': g.out_of_order,
                      'off_grid': g.off_grid,
                      'missing_total': None if exp is None else max(0, exp - int(len(t)))}
    return out


def compute(run: Run) -> dict[str, Any]:
    """All metrics of a run (see module docstring)."""
    result: dict[str, Any] = {'run': run.name, 'bag': str(run.path),
                              'sim_duration_s': None if run.end_ns is None else run.end_ns * 1e-9,
                              'l_f': run.l_f, 'l_r': run.l_r,
                              'lap_length_m': run.course.lap_length, 'counts': counts(run)}
    c = result['counts']
    result['course'] = {'file': getattr(run.course, 'name', '') or None,
                        'closed': bool(run.course.closed), 'length_m': run.course.lap_length}
    result['frames'] = {k: c[t] for k, t in (('camera', '/ssm/camera/image_raw'),
                                              ('mocap', '/ssm/mocap/markers')) if t in c}
    if run.odom is None or len(run.odom.t_ns) == 0:
        result.update(laps=[], overall=None, drift_episodes=[])
        return result
    od = run.odom
    front, rear = axle_positions(od, run.l_f, run.l_r)
    s_front = run.course.progress(front[:, 0], front[:, 1])
    crossings, _ = lap_crossings(od.t_ns, s_front, run.course)
    drifts = drift_episodes(run, od.t_ns, s_front, crossings)
    v_front, v_rear = axle_speeds(od, run.l_f, run.l_r)
    bounds = [od.t_ns[0] * 1e-9] + crossings + [od.t_ns[-1] * 1e-9]
    laps = []
    t_s = od.t_ns * 1e-9
    for k in range(len(bounds) - 1):
        a, b = bounds[k], bounds[k + 1]
        sel = (t_s >= a) & (t_s < b) if k < len(bounds) - 2 else (t_s >= a)
        lap = {'lap': k + 1, 'complete': k < len(crossings), 'start_s': a, 'end_s': b,
               'lap_time_s': b - a if k < len(crossings) else None}
        lap.update(tracking(run.course, front[sel], rear[sel]))
        lap.update(_tyre_peaks(run, a, b))
        lap['front_speed_mean'] = _mean(v_front[sel])
        lap['rear_speed_mean'] = _mean(v_rear[sel])
        in_lap = [d for d in drifts if d['lap'] == k + 1]
        lap['drift_count'] = len(in_lap)
        lap['drift_duration_s'] = sum(d['duration_s'] for d in in_lap)
        laps.append(lap)
    overall = {'laps_completed': len(crossings),
               'lap_time_mean_s': _mean(np.diff([bounds[0]] + crossings)) if crossings else None}
    overall.update(tracking(run.course, front, rear))
    overall.update(_tyre_peaks(run, -math.inf, math.inf))
    overall['front_speed_mean'] = _mean(v_front)
    overall['rear_speed_mean'] = _mean(v_rear)
    overall['drift_count'] = len(drifts)
    overall['drift_duration_s'] = sum(d['duration_s'] for d in drifts)
    if not run.course.closed:
        overall['progress_reached_m'] = float(np.max(s_front))
        overall['final_progress_m'] = float(s_front[-1])
        overall['final_offset_m'] = float(run.course.signed_distance(front[-1, 0], front[-1, 1]))
        ex, ey, eh = run.course.pose_at(run.course.lap_length)
        overall['final_beyond_end_m'] = float((front[-1, 0] - ex) * math.cos(eh)
                                              + (front[-1, 1] - ey) * math.sin(eh))
    result.update(laps=laps, overall=overall, drift_episodes=drifts)
    if run.markers is not None:
        result['mocap'] = _mocap(run)
    return result


def _tyre_peaks(run: Run, a_s: float, b_s: float) -> dict[str, Any]:
    if run.tyre is None:
        return {'front_slip_peak': None, 'rear_slip_peak': None}
    t = run.tyre['t_ns'] * 1e-9
    sel = (t >= a_s) & (t < b_s)
    nan = np.full(len(t), np.nan)
    return {'front_slip_peak': _signed_peak(run.tyre.get('front_slip_angle', nan)[sel]),
            'rear_slip_peak': _signed_peak(run.tyre.get('rear_slip_angle', nan)[sel])}


def _mocap(run: Run) -> dict[str, Any]:
    """Tracking seen by the motion capture alone (as in the experiment)."""
    from ssm_analysis.kinematics import marker_speed
    mk = run.markers
    assert mk is not None
    f_ok = np.isfinite(mk.front).all(axis=1)
    r_ok = np.isfinite(mk.rear).all(axis=1)
    out: dict[str, Any] = {'samples': int(len(mk.t_ns)), 'front_visible': int(f_ok.sum()),
                           'rear_visible': int(r_ok.sum())}
    if f_ok.any() and r_ok.any():
        out.update({f'marker_{k}': v for k, v in tracking(run.course, mk.front[f_ok][:, :2],
                                                          mk.rear[r_ok][:, :2]).items()})
    out['front_speed_mean'] = _mean(marker_speed(mk.t_ns, mk.front))
    out['rear_speed_mean'] = _mean(marker_speed(mk.t_ns, mk.rear))
    return out
