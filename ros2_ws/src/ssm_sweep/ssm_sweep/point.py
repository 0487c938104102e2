"""One sweep point: the headless loop with its arrays kept, ended once the status is decided.

``run_point(resolved, stability)`` is what a Dask worker runs. It steps
``ssm_bringup.headless.HeadlessLoop`` (bit-identical to the lockstep graph), keeping per
state what the bag's ``/ssm/vehicle/odom``, ``joint_states`` and ``tyre_state`` would hold,
and stops early when the controller declares the tape lost or the front axle is farther than
``stability.diverge_distance`` from the centreline (``SimulationDiverged`` from the plant
ends it too). The arrays become an ``ssm_analysis.run.Run`` in memory, so the metrics are
those of ``scripts/analyze`` with no bag written. The result is a JSON-able dict that
depends only on the parameters (wall-clock figures go under ``timing``).
"""
from __future__ import annotations

import math
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from ssm_analysis.run import Run
from ssm_bag.arrays import Odometry
from ssm_bringup import graph as graph_desc
from ssm_bringup.headless import HeadlessLoop
from ssm_sweep.criterion import Stability, evaluate, finite_or_none
from ssm_vehicle_sim.core.errors import SimulationDiverged
from ssm_vehicle_sim.core.plant import PlantOutput


class _Decided(Exception):
    """Raised inside the loop to end a point whose status is known (``lost_tape``,
    ``diverged``); the loop has no other way out between two steps."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


class RecordingLoop(HeadlessLoop):
    """``HeadlessLoop`` that also keeps the joint and tyre channels and stops when decided."""

    def __init__(self, resolved: dict[str, Any], stability: Stability) -> None:
        super().__init__(resolved, keep_odom=True)
        self.diverge_distance = stability.diverge_distance
        #: (arm angle, steer angle, front slip, rear slip, friction case) per state
        self.rows: list[tuple[float, float, float, float, int]] = []

    def _publish(self, out: PlantOutput) -> None:
        super()._publish(out)
        self.rows.append((out.arm_angle, out.steer_angle, out.front_slip, out.rear_slip,
                          out.friction_case))
        if self.controller.state == 'lost':
            raise _Decided('lost_tape', f'tape lost at t = {out.t_ns / 1e9:.3f} s')
        lf = self.vp.vehicle.l_f
        fx, fy = out.x + lf * math.cos(out.theta), out.y + lf * math.sin(out.theta)
        d = abs(float(self.course.signed_distance(fx, fy)))
        if not d <= self.diverge_distance:
            raise _Decided('diverged', f'front axle {d:.3f} m from the centreline at '
                           f't = {out.t_ns / 1e9:.3f} s (diverge_distance '
                           f'{self.diverge_distance} m)')


def odometry_from_rows(rows: list) -> Odometry:
    """The rows of ``HeadlessLoop.result.odom`` as ``ssm_bag.arrays.Odometry``, converted the
    way ``ssm_bag.arrays.odometry`` converts the bag's messages (yaw from the quaternion,
    unwrapped), so the analysis sees the same numbers as from a bag."""
    a = np.array(rows, dtype=float).reshape(-1, 10)
    t = np.array([r[0] for r in rows], dtype=np.int64)
    qx, qy, qz, qw = a[:, 3], a[:, 4], a[:, 5], a[:, 6]
    theta = np.unwrap(np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))
    c, s = np.cos(theta), np.sin(theta)
    vf, vl = a[:, 7], a[:, 8]
    return Odometry(t, a[:, 1], a[:, 2], theta, vf, vl, c * vf - s * vl, s * vf + c * vl, a[:, 9])


def build_run(loop: RecordingLoop, name: str = 'point') -> tuple[Run, np.ndarray, np.ndarray]:
    """The loop's arrays as a ``Run`` (no bag) plus measured arm and steer angles [rad]."""
    od = odometry_from_rows(loop.result.odom)
    n = len(od.t_ns)
    ch = np.array(loop.rows[:n], dtype=float).reshape(-1, 5)
    tyre = {'t_ns': od.t_ns, 'front_slip_angle': ch[:, 2], 'rear_slip_angle': ch[:, 3],
            'friction_case': ch[:, 4]}
    vp = loop.vp
    run = Run(name=name, path=Path(name), course=loop.course, l_f=vp.vehicle.l_f,
              l_r=vp.vehicle.l_r, odom=od, joints=None, tyre=tyre, log=None, markers=None,
              log_times={}, end_ns=int(od.t_ns[-1]) if n else None)
    return run, ch[:, 0], ch[:, 1]


def run_point(resolved: dict[str, Any], stability: Stability) -> dict[str, Any]:
    """Run one point headless; never raises (a failure is status ``error`` with its message)."""
    w0, c0 = time.perf_counter(), time.process_time()
    ended, message = None, ''
    loop = None
    try:
        loop = RecordingLoop(resolved, stability)
        sim = loop.vp.sim
        if sim.duration <= 0 and sim.laps <= 0:
            raise ValueError('a sweep point needs an end: duration or laps')
        try:
            loop.run()
        except _Decided as exc:
            ended, message = exc.status, str(exc)
        except SimulationDiverged as exc:
            ended, message = 'diverged', str(exc)
        run, arm, steer = build_run(loop)
        result = evaluate(run, stability, arm=arm, steer=steer,
                          look_ahead=resolved['controller'].look_ahead, ended=ended, message=message)
    except Exception as exc:  # noqa: BLE001 - a point's failure is its result, the sweep goes on
        result = {'status': 'error', 'stable': False,
                  'message': f'{type(exc).__name__}: {exc}'.strip(),
                  'traceback': traceback.format_exc(limit=6)}
    result = {k: finite_or_none(v) for k, v in result.items()}
    steps = len(loop.result.odom) if loop is not None else 0
    wall = time.perf_counter() - w0
    result['timing'] = {'wall_s': wall, 'cpu_s': time.process_time() - c0,
                        'sim_s': max(steps - 1, 0) / 1000.0, 'steps': steps}
    return result


def run_graph_point(resolved: dict[str, Any], stability: Stability, out_dir: str,
                    domain_id: int) -> dict[str, Any]:
    """Run one point as the five-process graph (``./scripts/run``) in its own ROS domain,
    with a bag, and evaluate the bag with the same criterion. Runs to the scenario's end."""
    import os
    import subprocess
    import sys

    from ssm_analysis.run import load_run
    from ssm_bag.arrays import joint_states
    from ssm_bag.reader import open_bag
    from ssm_sweep.spec import scenario_yaml

    w0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scen = out / 'scenario.yaml'
    scen.write_text(scenario_yaml(resolved))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    cmd = [sys.executable, '-m', 'ssm_bringup.launcher', '--scenario', str(scen), '--out',
           str(out / 'run'), '--no-analysis', '--quiet']
    try:
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        bag = out / 'run' / 'bag'
        if not bag.is_dir():
            raise RuntimeError(f'the graph run wrote no bag (exit {proc.returncode}): '
                               f'{proc.stderr.strip().splitlines()[-1:] or ""}')
        run = load_run(bag)
        js = joint_states(open_bag(bag))
        arm = np.interp(run.odom.t_ns, js.t_ns, js.position['camera_arm'])
        steer = np.interp(run.odom.t_ns, js.t_ns, js.position['rear_steer'])
        ended, message = None, ''
        if run.log is not None and 'tape_lost' in run.log and np.nanmax(run.log['tape_lost']) > 0:
            t_lost = run.log['t_ns'][np.flatnonzero(run.log['tape_lost'] > 0)[0]] / 1e9
            ended, message = 'lost_tape', f'tape lost at t = {t_lost:.3f} s (controller log)'
        elif proc.returncode != 0:
            last = proc.stderr.strip().splitlines()[-1:] or ['']
            ended = 'diverged' if 'diverged' in proc.stderr.lower() else None
            message = f'graph exit {proc.returncode}: {last[0]}'
            if ended is None:
                raise RuntimeError(message)
        result = evaluate(run, stability, arm=arm, steer=steer,
                          look_ahead=resolved['controller'].look_ahead, ended=ended,
                          message=message)
    except Exception as exc:  # noqa: BLE001 - a point's failure is its result
        result = {'status': 'error', 'stable': False, 'message': f'{type(exc).__name__}: {exc}'}
    result = {k: finite_or_none(v) for k, v in result.items()}
    sim = resolved[graph_desc.PLANT].sim
    result['timing'] = {'wall_s': time.perf_counter() - w0, 'sim_s': sim.duration, 'steps': 0}
    return result
