"""``scripts/compare BAG... --out DIR``: overlay several runs and tabulate their metrics.

Writes ``DIR/compare_fig4.png`` and ``DIR/compare_fig89.png`` (one colour per run),
``DIR/compare_metrics.md`` (a table, one column per run, also printed) and
``DIR/compare_metrics.json`` (every run's full metrics).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Callable

# ssm_analysis.cli first: it sets one BLAS thread before numpy loads (see there)
from ssm_analysis.cli import _json_default
from ssm_analysis import figures, metrics
from ssm_analysis.run import load_run
from ssm_bag.reader import bag_dir_of
from ssm_bag.errors import BagError

COLOURS = ('tab:blue', 'tab:red', 'tab:green', 'tab:purple', 'tab:orange', 'tab:brown',
           'tab:pink', 'tab:gray', 'tab:olive', 'tab:cyan')


def _fmt(scale: float, unit: str) -> Callable[[Any], str]:
    def f(v: Any) -> str:
        return '-' if v is None else f'{v * scale:.{3 if scale == 1 else 1}f} {unit}'.strip()
    return f


#: rows of the table: label, path into the metrics dict, formatter
ROWS: tuple[tuple[str, tuple, Callable[[Any], str]], ...] = (
    ('sim duration', ('sim_duration_s',), _fmt(1, 's')),
    ('laps completed', ('overall', 'laps_completed'), lambda v: '-' if v is None else str(v)),
    ('mean lap time', ('overall', 'lap_time_mean_s'), _fmt(1, 's')),
    ('front RMS, straights', ('overall', 'front_rms_straight'), _fmt(1e3, 'mm')),
    ('front max, straights', ('overall', 'front_max_straight'), _fmt(1e3, 'mm')),
    ('front RMS, curves', ('overall', 'front_rms_curve'), _fmt(1e3, 'mm')),
    ('front max, curves', ('overall', 'front_max_curve'), _fmt(1e3, 'mm')),
    ('rear offset mid-curve', ('overall', 'rear_offset_mid_curve_mean'), _fmt(1e3, 'mm')),
    ('peak front slip', ('overall', 'front_slip_peak'), _fmt(57.29577951308232, 'deg')),
    ('peak rear slip', ('overall', 'rear_slip_peak'), _fmt(57.29577951308232, 'deg')),
    ('drift episodes', ('overall', 'drift_count'), lambda v: '-' if v is None else str(v)),
    ('drift duration', ('overall', 'drift_duration_s'), _fmt(1, 's')),
    ('mean front axle speed', ('overall', 'front_speed_mean'), _fmt(1, 'm/s')),
    ('mean rear axle speed', ('overall', 'rear_speed_mean'), _fmt(1, 'm/s')),
)


def _get(d: Any, path: tuple) -> Any:
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def _count_cell(m: dict, topic: str) -> str:
    c = m['counts'].get(topic)
    if c is None or c['expected'] is None:
        return '-'
    return f'{c["received"]}/{c["expected"]} ({c["missing_gaps"]} in gaps)'


def table(all_metrics: list[dict]) -> str:
    """Markdown table: one row per metric, one column per run."""
    head = '| metric | ' + ' | '.join(m['run'] for m in all_metrics) + ' |'
    lines = [head, '|' + '---|' * (len(all_metrics) + 1)]
    for label, path, fmt in ROWS:
        lines.append(f'| {label} | ' + ' | '.join(fmt(_get(m, path)) for m in all_metrics) + ' |')
    for topic in ('/ssm/vehicle/odom', '/ssm/camera/image_raw', '/ssm/mocap/markers',
                  '/ssm/controller/log'):
        lines.append(f'| {topic} received/expected | '
                     + ' | '.join(_count_cell(m, topic) for m in all_metrics) + ' |')
    return '\n'.join(lines)


def compare(bags: list[Path], out: Path, labels: list[str] | None = None) -> list[dict]:
    """Load each run, write the overlays and the tables into ``out``; return all metrics.

    ``labels`` name the runs in the legends and the table (default: their folder names).
    """
    if labels is not None and len(labels) != len(bags):
        raise ValueError(f'{len(labels)} labels for {len(bags)} bags; give one --label per bag')
    out.mkdir(parents=True, exist_ok=True)
    runs = [load_run(b) for b in bags]
    for r, label in zip(runs, labels or []):
        r.name = label
    names = [r.name for r in runs]
    for i, r in enumerate(runs):  # make legend labels unique
        if names.count(r.name) > 1:
            r.name = f'{r.name}#{i + 1}'
    all_metrics = [metrics.compute(r) for r in runs]
    for draw, fname, title in ((figures.fig4_axes, 'compare_fig4.png',
                                'plant ground truth (cf. Fig. 4)'),
                               (figures.mocap_axes, 'compare_fig89.png',
                                'motion capture and controller log (cf. Figs. 8/9)')):
        fig, axes = figures.new_figure(f'{len(runs)} runs: {title}')
        figures.draw_course(axes[0], runs[0].course)
        for i, r in enumerate(runs):
            draw(axes, r, colour=COLOURS[i % len(COLOURS)], solo=False)
        figures.finish(fig, axes, out / fname)
    text = table(all_metrics)
    (out / 'compare_metrics.md').write_text(text + '\n')
    (out / 'compare_metrics.json').write_text(json.dumps(all_metrics, indent=1,
                                                         default=_json_default))
    return all_metrics


def main(argv: list[str] | None = None) -> int:
    """Entry point of scripts/compare."""
    ap = argparse.ArgumentParser(prog='scripts/compare', description=__doc__.split('\n')[0])
    ap.add_argument('bags', type=Path, nargs='+', help='bag directories (or run folders)')
    ap.add_argument('--out', type=Path, default=None,
                    help='output directory (default compare/<timestamp> in the current folder)')
    ap.add_argument('--label', action='append', metavar='NAME',
                    help='name of a run in legends and table, once per bag in order '
                    '(default: the folder names)')
    args = ap.parse_args(argv)
    if args.out is None:
        from datetime import datetime
        args.out = Path('compare') / datetime.now().strftime('%Y%m%d-%H%M%S')
    args.bags = [bag_dir_of(b) for b in args.bags]
    if args.label and len(args.label) != len(args.bags):
        ap.error(f'{len(args.label)} --label for {len(args.bags)} bags; give one per bag, in order')
    try:
        all_metrics = compare(args.bags, args.out, args.label)
    except BagError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(table(all_metrics))
    print(f'wrote compare_fig4.png, compare_fig89.png, compare_metrics.md/.json to {args.out}')
    return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
