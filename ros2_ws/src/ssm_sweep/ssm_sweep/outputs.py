"""results.csv, timings.csv and sweep.json of a sweep, from the points written so far.

results.csv is a pure function of the spec and the code: one row per point and seed in the
spec's order, read back from ``points/<id>/metrics.json`` (floats as ``repr``, which
round-trips exactly; empty for a missing value), no wall-clock column. Points not run yet
(an interrupted sweep) have no row. Wall-clock figures go to timings.csv.
"""
from __future__ import annotations

import csv
import io
import json
import subprocess
from pathlib import Path
from typing import Any

from ssm_sweep.criterion import METRICS, STATUSES
from ssm_sweep.spec import SweepSpec


def load_results(out: Path, spec: SweepSpec) -> list[dict[str, Any]]:
    """The metrics.json of every finished point, in the spec's order."""
    rows = []
    for p in spec.points:
        f = out / 'points' / p.id / 'metrics.json'
        if f.is_file():
            rows.append(json.loads(f.read_text()))
    return rows


def _cell(v: Any) -> str:
    if v is None:
        return ''
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def results_csv(spec: SweepSpec, rows: list[dict[str, Any]]) -> str:
    """The text of results.csv (see module docstring)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    cols = spec.columns
    w.writerow(['id', *cols, 'seed', 'status', 'stable', *METRICS, 'message'])
    for r in rows:
        w.writerow([r['id'], *(_cell(r['values'][c]) for c in cols), r['seed'], r['status'],
                    _cell(r['stable']), *(_cell(r.get(m)) for m in METRICS),
                    (r.get('message') or '').replace('\n', ' ')])
    return buf.getvalue()


def timings_csv(out: Path, spec: SweepSpec) -> str:
    """id, worker, wall seconds, sim seconds and sim seconds per wall second of each point."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(['id', 'worker', 'wall_s', 'sim_s', 'sim_per_wall'])
    for p in spec.points:
        f = out / 'points' / p.id / 'timing.json'
        if not f.is_file():
            continue
        t = json.loads(f.read_text())
        wall, sim = t.get('wall_s'), t.get('sim_s')
        rate = sim / wall if wall and sim is not None else None
        w.writerow([p.id, t.get('worker', ''), _cell(wall), _cell(sim), _cell(rate)])
    return buf.getvalue()


def code_version(root: Path) -> dict[str, Any]:
    """``git describe --always --dirty`` of the checkout holding ``root`` (None outside git)."""
    try:
        text = subprocess.run(['git', 'describe', '--always', '--dirty', '--tags'], cwd=root,
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        text = ''
    return {'describe': text or None, 'dirty': text.endswith('-dirty') if text else None}


def sweep_json(spec: SweepSpec, rows: list[dict[str, Any]], *, engine: dict[str, Any],
               complete: bool, wall_s: float, mode: str) -> str:
    """The sweep's record: spec, code version, engine and workers, counts per status."""
    counts = {s: sum(r['status'] == s for r in rows) for s in STATUSES}
    doc = {'spec': spec.raw, 'spec_file': str(spec.path) if spec.path else None,
           'code': code_version(Path(__file__).resolve().parent), 'mode': mode,
           'engine': engine, 'points_total': len(spec.points), 'points_done': len(rows),
           'complete': complete, 'counts': counts, 'wall_s': round(wall_s, 3)}
    return json.dumps(doc, indent=1, sort_keys=True, default=str) + '\n'
