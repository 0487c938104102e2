"""The ``sweep`` section of ``./scripts/bench``: how fast ``scripts/sweep`` turns points out.

The same ``points`` points (``controller.kp`` values around 1, so every point runs its full
``duration``) are swept twice through ``ssm_sweep.engine`` on an embedded LocalCluster:
with one worker, then with ``workers`` (default: one per core). Cluster start-up and the
workers' imports happen before the clock starts (``engine.connect`` warms the workers up).

* ``one_worker_rtf``: sim seconds per wall second of one worker, point time as the worker
  measures it (the headless loop plus the in-memory metrics); ``one_worker_rtf_cpu`` the
  same per CPU second of the worker (what the point costs, whatever the machine's load);
* ``throughput_sim_per_wall``: sim seconds per wall second of the whole sweep, first submit
  to last result written, for 1 and W workers (``throughput_1``, ``throughput_w``); ``scaling`` = W-worker throughput /
  (W x 1-worker throughput);
* ``overhead_pct``: Dask's share of a point on one worker, (sweep wall - sum of point walls)
  / sweep wall: scheduling, transfer, the client's writing of the point's files.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from ssm_sweep import engine
from ssm_sweep.spec import parse


def _sweep(points: int, duration: float, workers: int, scenario: str, seed: int) -> dict:
    kps = [round(0.9 + 0.2 * i / max(points - 1, 1), 6) for i in range(points)]
    spec = parse({'scenario': scenario, 'duration': duration, 'seeds': [seed],
                  'grid': {'controller.kp': kps}, 'stability': {'skip_laps': 0}})
    out = Path(tempfile.mkdtemp(prefix='ssm-bench-sweep-'))
    try:
        client, cluster = engine.connect(None, workers)
        outcome = engine.run_points(spec.points, spec.stability, out, client=client,
                                    cluster=cluster, graph=False, on_progress=lambda *a: None)
        timings = [engine_timing(out, p.id) for p in spec.points]
    finally:
        shutil.rmtree(out, ignore_errors=True)
    sim = sum(t['sim_s'] for t in timings)
    point_wall = sum(t['wall_s'] for t in timings)
    point_cpu = sum(t['cpu_s'] for t in timings)
    return {'workers': workers, 'points': points, 'sim_s': round(sim, 3),
            'sweep_wall_s': round(outcome.wall_s, 3), 'point_wall_s': round(point_wall, 3),
            'throughput': sim / outcome.wall_s, 'point_rtf': sim / point_wall,
            'point_rtf_cpu': sim / point_cpu,
            'overhead_pct': 100.0 * (outcome.wall_s * workers - point_wall) / (outcome.wall_s * workers)}


def engine_timing(out: Path, point_id: str) -> dict:
    import json
    return json.loads((out / 'points' / point_id / 'timing.json').read_text())


def sweep_figures(scenario: str, duration: float, seed: int | None, points: int = 8,
                  workers: int | None = None) -> dict:
    """The figures of the module docstring for one repetition."""
    w = workers or os.cpu_count() or 1
    one = _sweep(points, duration, 1, scenario, seed or 1)
    many = _sweep(points, duration, w, scenario, seed or 1) if w > 1 else one
    return {'one_worker_rtf': round(one['point_rtf'], 3),
            'one_worker_rtf_cpu': round(one['point_rtf_cpu'], 3),
            'throughput_1': round(one['throughput'], 3),
            'workers': w, 'throughput_w': round(many['throughput'], 3),
            'scaling': round(many['throughput'] / (w * one['throughput']), 3),
            'overhead_pct': round(one['overhead_pct'], 2),
            'overhead_pct_w': round(many['overhead_pct'], 2),
            'point_wall_s_mean': round(one['point_wall_s'] / points, 3)}
