"""``scripts/analyze BAG [--out DIR]``: figures and metrics.json of one run.

Writes ``DIR/figures/fig4_ground_truth.png`` (needs odom / joint_states / tyre_state),
``DIR/figures/fig89_mocap.png`` (needs mocap markers or the controller log) and
``DIR/metrics.json``; prints a short summary. ``DIR`` defaults to the run folder that holds
the bag directory (``OUT`` for ``OUT/bag``), the layout of ./scripts/run.
Exit code 2 with one line naming the repair command for a damaged bag.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

# One BLAS thread, set before numpy is first imported (no effect if it already is): the
# analysis is one thread of small array operations, and OpenBLAS's pool of one thread per
# core only spins beside it. Measured on the 2-core machine (a 20 s bag, 2026-12-22,
# farm-bench, 15 pairs, docs/bench_logs/2026-12-22/farm_bench_blas.txt): the whole
# scripts/analyze 1.05 -> 0.83 CPU s (medians), the same wall time and the same output.
# An OPENBLAS_NUM_THREADS of the caller's is kept.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

from ssm_analysis import figures, metrics  # noqa: E402  (after the BLAS setting)
from ssm_analysis.run import CourseFileError, load_run  # noqa: E402
from ssm_bag.reader import bag_dir_of  # noqa: E402
from ssm_bag.errors import BagError  # noqa: E402


def summary_lines(m: dict) -> list[str]:
    """Human summary of a metrics dict."""
    o = m.get('overall')
    lines = [f'run {m["run"]}: sim {m["sim_duration_s"] or 0:.3f} s']
    course = m.get('course') or {}
    if o and course.get('closed') is False:
        lines.append(f'  open course {course.get("file")}: front axle reached '
                     f'{o["progress_reached_m"]:.3f} of {course["length_m"]:.3f} m and stopped '
                     f'{_mm(o["final_beyond_end_m"])} mm past the end line; front RMS '
                     f'straight/curve {_mm(o["front_rms_straight"])}/{_mm(o["front_rms_curve"])} mm')
    elif o:
        lines.append(f'  laps completed {o["laps_completed"]}, mean lap time '
                     + (f'{o["lap_time_mean_s"]:.3f} s' if o['lap_time_mean_s'] else '-'))
        for lap in m['laps']:
            lt = f'{lap["lap_time_s"]:.3f} s' if lap['lap_time_s'] else '(partial)'
            lines.append(f'  lap {lap["lap"]}: {lt}, front RMS straight/curve '
                         f'{_mm(lap["front_rms_straight"])}/{_mm(lap["front_rms_curve"])} mm, '
                         f'rear mid-curve offset {_mm(lap["rear_offset_mid_curve_mean"])} mm, '
                         f'drifts {lap["drift_count"]}')
    if o:
        lines.append(f'  drift episodes {o["drift_count"]} ({o["drift_duration_s"]:.3f} s)')
    for topic, c in m['counts'].items():
        if c['expected'] is not None:
            lines.append(f'  {topic}: {c["received"]}/{c["expected"]} received, '
                         f'{c["missing_gaps"]} missing in gaps'
                         + (', MORE THAN ITS STAMP GRID HOLDS' if over_count(c) else ''))
    return lines


def over_count(c: dict) -> bool:
    """A topic with more messages than its stamp grid holds: two graphs were recorded."""
    return c['expected'] is not None and c['received'] > c['expected']


def over_count_error(m: dict) -> str | None:
    """The error line for a bag holding more messages than the run produced, or None."""
    topics = [t for t, c in m['counts'].items() if over_count(c)]
    if not topics:
        return None
    return (f'error: {", ".join(topics)} hold more messages than the run produced: another graph '
            f'published on the same DDS domain while it was recorded, so the bag mixes two runs '
            f'(./scripts/run gives each run its own domain unless --domain env is given)')


def _mm(v: float | None) -> str:
    return '-' if v is None else f'{v * 1e3:.1f}'


def analyze(bag: Path, out: Path, course_file: str | None = None) -> dict:
    """Load the run, write its figures and metrics.json into ``out``; return the metrics."""
    run = load_run(bag, course_file=course_file)
    figdir = out / 'figures'
    figdir.mkdir(parents=True, exist_ok=True)
    m = metrics.compute(run)
    files = []
    if run.odom is not None or run.tyre is not None or run.joints is not None:
        files.append('figures/' + figures.save_fig4(run, figdir / 'fig4_ground_truth.png').name)
    if run.markers is not None or run.log is not None:
        files.append('figures/' + figures.save_mocap(run, figdir / 'fig89_mocap.png').name)
    m['figures'] = files
    (out / 'metrics.json').write_text(json.dumps(m, indent=1, allow_nan=False,
                                                 default=_json_default))
    return m


def _json_default(o):
    import numpy as np
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f'not JSON serialisable: {type(o)}')


def main(argv: list[str] | None = None) -> int:
    """Entry point of scripts/analyze."""
    ap = argparse.ArgumentParser(prog='scripts/analyze', description=__doc__.split('\n')[0])
    ap.add_argument('bag', type=Path, help='bag directory (OUT/bag), or the run folder OUT')
    ap.add_argument('--out', type=Path, default=None, help='output directory')
    ap.add_argument('--course', default=None, metavar='FILE',
                    help='course file of the run (default: the one the bag names, else the oval)')
    args = ap.parse_args(argv)
    args.bag = bag_dir_of(args.bag)
    out = args.out or args.bag.resolve().parent
    before = {p for p in ('metrics.json', 'figures/fig4_ground_truth.png', 'figures/fig89_mocap.png')
              if (out / p).exists()}
    try:
        m = analyze(args.bag, out, args.course)
    except BagError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    except CourseFileError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print('\n'.join(summary_lines(m)))
    written = m['figures'] + ['metrics.json']
    replaced = [p for p in written if p in before]
    print(f'wrote {", ".join(written)} to {out}'
          + (f' (replacing the {len(replaced)} already there; --out DIR keeps them)' if replaced else ''))
    error = over_count_error(m)
    if error:
        print(error, file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
