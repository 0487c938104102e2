"""``./scripts/bench``: how fast the graph runs, per part and as a whole.

    ./scripts/bench                               # 3 repetitions of 5 s sim, high_speed
    ./scripts/bench --repeat 5 --duration 10 --realtime-duration 60
    ./scripts/bench --short                       # CI form: 2 s sim, 1 repetition
    ./scripts/bench --compare runs/old/bench.json # which figures moved by more than 10 %

Sections (each figure is the median of ``--repeat`` runs, with min and max):

* ``lockstep``: the full graph (``./scripts/run`` through the launcher, recording, no
  analysis) for ``--duration`` sim seconds: real-time factor (sim s / wall s from "graph
  ready" to the last step, as the plant measures it), wall time, CPU per process, frames
  and messages missing from the bag;
* ``compose``: the same lockstep run with ``./scripts/run --compose`` (every node in one
  process), in the same repetition so that the two can be compared as a ratio;
* ``realtime``: the lockstep section's graph in ``--realtime`` mode: camera rate, late and lost frames, worst
  step lag, share of steps more than 2 ms behind the wall clock;
* ``components``: in-process render / detect us per frame, plant us per sim ms, recorder
  messages/s and MB/s;
* ``headless``: real-time factor of the core loop without ROS (``ssm_bringup.headless``);
* ``floor``: the messaging floor (``ssm_bench.floor``): five processes with the
  graph's topics, QoS and message sizes but no computing; its lockstep rate bounds what the
  graph can reach on this machine with rclpy + Fast DDS;
* ``record``, ``record_cost``, ``analysis``, ``e2e`` (``ssm_bench.pipeline``): recording
  overhead and bag size, where recording's cost goes (by topic group), the analysis against
  the code of ``--ref`` on the same bag (``--analysis-bag``, else the ``record`` section's
  bag), and ``./scripts/run`` from command to summary;
* ``playback``, ``foxglove``: ``scripts/bag play`` of a recorded run and the live view's
  cost to the lockstep graph (``ssm_bench.playback``);
* ``sweep``: ``scripts/sweep``'s engine (``ssm_bench.sweep``): one worker's real-time factor,
  W workers' throughput against W x one worker, Dask's per-point overhead.

Targets are reported (PASS / FAIL column, on the median; counts that must be zero on the
worst repetition), never asserted; exit code 0 unless a run could
not be made at all. The machine is shared and noisy: the load average is recorded.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from datetime import datetime
from pathlib import Path

from ssm_bench import floor as bench_floor, graph_run as bench_graph, parts as bench_parts
from ssm_bench import pipeline
from ssm_bench import playback as bench_playback
from ssm_bench import sweep as bench_sweep

#: (section, figure) -> (comparison, threshold, text)
TARGETS = {
    ('lockstep', 'rtf'): ('>=', 1.5, 'RTF >= 1.5'),
    ('lockstep', 'frames_missing'): ('==', 0, 'zero frames dropped'),
    ('lockstep', 'messages_missing'): ('==', 0, 'zero messages dropped'),
    ('compose', 'rtf'): ('>=', 1.5, 'RTF >= 1.5'),
    ('compose', 'frames_missing'): ('==', 0, 'zero frames dropped'),
    ('compose', 'messages_missing'): ('==', 0, 'zero messages dropped'),
    ('realtime', 'camera_rate_hz'): ('>=', 999.0, 'mean camera rate >= 999 Hz'),
    ('realtime', 'lost_frames'): ('==', 0, 'zero frames missing from the bag'),
    ('realtime', 'share_steps_over_2ms_pct'): ('<', 1.0, '< 1 % of steps > 2 ms behind'),
    ('headless', 'rtf'): ('>=', 4.0, 'headless >= 4x real time'),
    ('record', 'rtf_ratio'): ('>=', 0.9, 'RTF recording / not >= 0.9'),
    ('record', 'bag_mb_per_sim_s'): ('<', 3.0, '< 3 MB per sim s'),
    ('analysis', 'speedup_wall'): ('>=', 10.0, '>= 10x faster than --ref'),
    ('analysis', 'speedup_cpu'): ('>=', 10.0, '>= 10x less CPU than --ref'),
    ('analysis', 'wall_per_sim_s'): ('<', 0.1, '< 10 % of sim time'),
    ('analysis', 'metrics_differ'): ('==', 0, 'metrics.json = --ref\'s'),
    ('e2e', 'e2e_excess_s'): ('<', 5.0, 'wall < 1.3 x stepping + 5 s'),
    ('playback', 'lockstep_rtf'): ('>=', 2.0, 'bag play --lockstep into one subscriber >= 2x real time'),
    ('playback', 'lockstep_missing'): ('==', 0, 'the subscriber misses nothing'),
    ('playback', 'rate2_over_rate1'): ('<', 0.55, '--rate 2 halves the wall time'),
    ('foxglove', 'rtf_ratio'): ('>=', 0.9, 'lockstep RTF with --foxglove and a client within 10 %'),
    ('foxglove', 'rtf_ratio_no_record'): ('>=', 0.9, 'the same with --no-record (the view a process of its own)'),
    ('sweep', 'one_worker_rtf'): ('>=', 4.0, 'one sweep worker >= 4x real time'),
    ('sweep', 'scaling'): ('>=', 0.85, 'W workers >= 0.85 x W x one worker'),
    ('sweep', 'overhead_pct'): ('<', 5.0, 'Dask overhead < 5 % of a point'),
}
#: figures where a larger value is better (for the --compare wording)
HIGHER_IS_BETTER = ('rtf', 'rtf_cpu', 'camera_rate_hz', 'recorder_msgs_per_s', 'recorder_mb_per_s',
                    'steps_per_s', 'rtf_bound', 'rtf_ratio', 'speedup_wall', 'speedup_cpu',
                    'speedup_data_cpu', 'lockstep_rtf', 'rtf_with', 'rtf_without',
                    'rtf_ratio_no_record', 'rtf_with_no_record', 'rtf_without_no_record')
MOVE = 0.10
SECTIONS = ('lockstep', 'compose', 'realtime', 'components', 'headless', 'floor', 'record',
            'record_cost', 'analysis', 'e2e', 'playback', 'foxglove', 'sweep')


def machine() -> dict:
    """nproc, CPU model, load average, Python, date."""
    model = ''
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return {'nproc': os.cpu_count(), 'cpu_model': model, 'loadavg': list(os.getloadavg()),
            'python': platform.python_version(), 'date': datetime.now().isoformat(timespec='seconds'),
            'rmw': os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp (default)'),
            'fastdds_transports': os.environ.get('FASTDDS_BUILTIN_TRANSPORTS', '(default)')}


def summarise(samples: list[dict]) -> dict:
    """{figure: {median, min, max, n}} over repetitions (numeric figures only)."""
    keys = []
    for s in samples:
        keys += [k for k in s if k not in keys]
    out = {}
    for k in keys:
        vals = [s[k] for s in samples if isinstance(s.get(k), (int, float))]
        if vals:
            out[k] = {'median': statistics.median(vals), 'min': min(vals), 'max': max(vals),
                      'n': len(vals)}
    return out


#: counts that must be zero in every run: judged on the worst repetition, not the median
WORST_CASE = ('frames_missing', 'messages_missing', 'lost_frames', 'metrics_differ')


def verdict(section: str, figure: str, summary: dict) -> str:
    """PASS / FAIL of a figure's summary against its target ('' when it has none)."""
    t = TARGETS.get((section, figure))
    if t is None:
        return ''
    op, thr, _ = t
    value = summary['max'] if figure in WORST_CASE else summary['median']
    ok = {'>=': value >= thr, '==': value == thr, '<': value < thr}[op]
    return 'PASS' if ok else 'FAIL'


def table(result: dict) -> str:
    """The printed table: section, figure, median, min, max, target, pass/fail."""
    rows = [('section', 'figure', 'median', 'min', 'max', 'target', '')]
    for section, figs in result['figures'].items():
        for fig, s in figs.items():
            t = TARGETS.get((section, fig))
            rows.append((section, fig, _fmt(s['median']), _fmt(s['min']), _fmt(s['max']),
                         t[2] if t else '', verdict(section, fig, s)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return '\n'.join('  '.join(c.ljust(w) if i < 2 or i > 4 else c.rjust(w)
                               for i, (c, w) in enumerate(zip(r, widths))).rstrip() for r in rows)


def _fmt(v: float) -> str:
    if isinstance(v, int) or float(v).is_integer() and abs(v) >= 100:
        return str(int(v))
    return f'{v:.3g}' if abs(v) < 10 else f'{v:.1f}'


def compare(new: dict, old: dict) -> list[str]:
    """Lines naming every median that moved by more than 10 % (better / worse)."""
    lines = []
    for section, figs in new['figures'].items():
        for fig, s in figs.items():
            o = old.get('figures', {}).get(section, {}).get(fig)
            if o is None:
                continue
            a, b = o['median'], s['median']
            if a == b:
                continue
            rel = (b - a) / abs(a) if a else float('inf')
            if abs(rel) <= MOVE:
                continue
            higher = fig in HIGHER_IS_BETTER or fig.endswith('_per_s')
            lower = fig.endswith(('_us', '_us_per_frame', '_us_per_sim_ms', '_s', 'missing',
                                  '_frames', '_pct', '_ms', 'us_per_step', '_us_per_msg')) or \
                fig.startswith('cpu_s.')
            better = (rel > 0) if higher else (rel < 0) if lower else None
            word = '' if better is None else (' (better)' if better else ' (worse)')
            pct = f'{rel * 100:+.0f} %' if a else 'from 0'
            lines.append(f'{section}.{fig}: {_fmt(a)} -> {_fmt(b)} ({pct}){word}')
    return lines


def parse_args(argv):
    ap = argparse.ArgumentParser(prog='scripts/bench', description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--repeat', type=int, default=3, help='repetitions per figure (default 3)')
    ap.add_argument('--duration', type=float, default=5.0, help='sim seconds per run (default 5)')
    ap.add_argument('--realtime-duration', type=float,
                    help='sim seconds of the realtime runs (default: --duration; the README\'s '
                    '60 s figures: --only realtime --repeat 1 --realtime-duration 60)')
    ap.add_argument('--scenario', default='high_speed',
                    help='scenario of every graph run, as for scripts/run (default high_speed)')
    ap.add_argument('--seed', type=int, default=1,
                    help='seed of every random source in every run (default 1)')
    ap.add_argument('--sweep-points', type=int, default=8,
                    help='points of each sweep of the sweep section (default 8)')
    ap.add_argument('--sweep-workers', type=int,
                    help='workers of the sweep section\'s parallel sweep (default: one per core)')
    ap.add_argument('--short', action='store_true', help='CI form: 2 s sim, 1 repetition')
    ap.add_argument('--out', help='output folder (default runs/bench-<timestamp>/)')
    ap.add_argument('--json', help='where to write bench.json (default OUT/bench.json)')
    ap.add_argument('--compare', metavar='OLD.json', help='say which figures moved by > 10 %%')
    ap.add_argument('--only', action='append', choices=SECTIONS,
                    help='run only these sections (repeatable)')
    ap.add_argument('--realtime-compose', action='store_true',
                    help='the realtime section runs with ./scripts/run --compose')
    ap.add_argument('--launch-arg', action='append', default=[], metavar='ARG',
                    help='extra launcher argument for the graph runs (repeatable)')
    ap.add_argument('--ref', default=pipeline.REF_BEFORE_ISSUE_17,
                    help='git commit whose analysis the analysis section compares with '
                    f'(default {pipeline.REF_BEFORE_ISSUE_17}, before issue 17)')
    ap.add_argument('--analysis-bag', type=Path,
                    help='bag for the analysis section (default: the record section\'s, else '
                    'one made with --duration)')
    args = ap.parse_args(argv)
    if args.analysis_bag is not None and not (args.analysis_bag / 'metadata.yaml').exists():
        ap.error(f'--analysis-bag {args.analysis_bag}: not a bag directory (no metadata.yaml)')
    if args.compare:  # checked before minutes of runs, not after
        try:
            old = json.loads(Path(args.compare).read_text())
            if not isinstance(old, dict) or not isinstance(old.get('figures'), dict):
                raise ValueError('no "figures" object')
        except (OSError, ValueError) as exc:
            ap.error(f'--compare {args.compare}: not a readable bench.json ({exc})')
        args.compare_data = old
    if args.repeat < 1 or args.duration <= 0:
        ap.error(f'--repeat must be >= 1 and --duration > 0 (got {args.repeat}, {args.duration})')
    if args.short:
        args.repeat, args.duration = 1, min(args.duration, 2.0)
        args.sweep_points = min(args.sweep_points, 4)
        args.realtime_duration = min(args.realtime_duration or 2.0, 2.0)
    return args


def run(args) -> dict:
    out = Path(args.out or Path('runs') / f'bench-{datetime.now():%Y%m%d-%H%M%S}').resolve()
    out.mkdir(parents=True, exist_ok=True)
    sections = [s for s in SECTIONS if s in (args.only or SECTIONS)]
    rt_dur = args.realtime_duration or args.duration
    samples: dict[str, list[dict]] = {s: [] for s in sections}
    raw: dict[str, list[dict]] = {s: [] for s in sections}
    launch = dict(scenario=args.scenario, seed=args.seed, extra=args.launch_arg)
    t0 = time.monotonic()
    load_start = list(os.getloadavg())
    ref = pipeline.ref_tree(args.ref) if 'analysis' in sections else None
    if ref is not None and ref[1] is None:
        _log(f'analysis: {ref[2]}; measuring this checkout alone')
    for i in range(args.repeat):
        if 'lockstep' in sections:
            r = bench_graph.run_graph(out / f'lockstep-{i}', args.duration, **launch)
            raw['lockstep'].append(r)
            _log(f'lockstep {i + 1}/{args.repeat}: exit {r["exit_code"]}, RTF {r.get("rtf")}')
            if r['exit_code'] == 0:
                samples['lockstep'].append(bench_graph.graph_figures(r))
        if 'compose' in sections:
            r = bench_graph.run_graph(out / f'compose-{i}', args.duration, **{**launch, 'compose': True})
            raw['compose'].append(r)
            _log(f'compose {i + 1}/{args.repeat}: exit {r["exit_code"]}, RTF {r.get("rtf")}')
            if r['exit_code'] == 0:
                samples['compose'].append(bench_graph.graph_figures(r))
        if 'realtime' in sections:
            r = bench_graph.run_graph(out / f'realtime-{i}', rt_dur, realtime=True,
                                      compose=args.realtime_compose, **launch)
            raw['realtime'].append(r)
            _log(f'realtime {i + 1}/{args.repeat}: exit {r["exit_code"]}, late {r.get("late_steps")}, '
                 f'missing {r.get("missing_frames")}')
            if r['exit_code'] == 0:
                samples['realtime'].append(bench_graph.realtime_figures(r))
        if 'components' in sections:
            samples['components'].append(bench_parts.components(args.scenario, min(args.duration, 2.0),
                                                                out, args.seed))
            _log(f'components {i + 1}/{args.repeat}: {samples["components"][-1]}')
        if 'headless' in sections:
            samples['headless'].append(bench_parts.headless_figures(args.scenario, args.duration, args.seed))
            _log(f'headless {i + 1}/{args.repeat}: {samples["headless"][-1]}')
        if 'sweep' in sections:
            samples['sweep'].append(bench_sweep.sweep_figures(args.scenario, args.duration, args.seed,
                                                              points=args.sweep_points,
                                                              workers=args.sweep_workers))
            _log(f'sweep {i + 1}/{args.repeat}: {samples["sweep"][-1]}')
        if 'floor' in sections:
            try:
                samples['floor'].append(bench_floor.floor_figures(int(round(args.duration * 1000))))
                raw['floor'].append({'exit_code': 0, **samples['floor'][-1]})
            except RuntimeError as exc:
                raw['floor'].append({'exit_code': 1, 'error': str(exc)})
            _log(f'floor {i + 1}/{args.repeat}: {raw["floor"][-1]}')
        if 'record' in sections:
            f = pipeline.record_figures(out / f'record-{i}', args.duration, flip=bool(i % 2),
                                        **launch)
            raw['record'].append({'exit_code': 0 if f else 1, **(f or {})})
            if f:
                samples['record'].append(f)
            _log(f'record {i + 1}/{args.repeat}: {f}')
        if 'record_cost' in sections:
            f = pipeline.record_cost_figures(out / f'record_cost-{i}', args.duration,
                                             flip=bool(i % 2), **launch)
            raw['record_cost'].append({'exit_code': 0 if f else 1, **(f or {})})
            if f:
                samples['record_cost'].append(f)
            _log(f'record_cost {i + 1}/{args.repeat}: {f}')
        if 'analysis' in sections:
            bag = args.analysis_bag or out / f'record-{i}' / 'record' / 'bag'
            if not (bag / 'metadata.yaml').exists():
                bag = out / 'analysis-run' / 'bag'
                if not bag.exists():
                    bench_graph.run_graph(bag.parent, args.duration, **launch)
            try:
                f = pipeline.analysis_figures(bag, out / f'analysis-{i}', ref[1])
                samples['analysis'].append(f)
                raw['analysis'].append({'exit_code': 0, 'bag': str(bag), **f})
            except (RuntimeError, OSError) as exc:
                raw['analysis'].append({'exit_code': 1, 'error': str(exc)})
            _log(f'analysis {i + 1}/{args.repeat}: {raw["analysis"][-1]}')
        if 'e2e' in sections:
            f = pipeline.e2e_figures(out / f'e2e-{i}', args.scenario, args.seed, args.launch_arg,
                                     args.duration if args.short else None)
            raw['e2e'].append({'exit_code': 0 if f else 1, **(f or {})})
            if f:
                samples['e2e'].append(f)
            _log(f'e2e {i + 1}/{args.repeat}: {f}')
        for section in ('playback', 'foxglove'):
            if section not in sections:
                continue
            try:
                if section == 'playback':
                    bag = bench_playback.record(out / f'playback-{i}', args.duration, args.seed)
                    fig = bench_playback.playback_figures(bag, args.duration)
                else:
                    fig = bench_playback.foxglove_figures(out / f'foxglove-{i}', args.duration,
                                                          args.seed, i)
                samples[section].append(fig)
                raw[section].append({'exit_code': 0, **fig})
            except (RuntimeError, OSError, ValueError) as exc:
                raw[section].append({'exit_code': 1, 'error': str(exc)})
            _log(f'{section} {i + 1}/{args.repeat}: {raw[section][-1]}')
    if ref is not None:
        ref[0].cleanup()
    result = {'out': str(out), 'machine': {**machine(), 'loadavg_start': load_start}, 'command': ['scripts/bench'] + list(args.argv),
              'settings': {'repeat': args.repeat, 'duration': args.duration, 'realtime_duration': rt_dur,
                           'scenario': args.scenario, 'seed': args.seed, 'realtime_compose': args.realtime_compose,
                           'launch_args': args.launch_arg, 'ref': args.ref,
                           'ref_unavailable': ref[2] if ref is not None else '',
                           'analysis_bag': str(args.analysis_bag or '')},
              'bench_wall_s': round(time.monotonic() - t0, 1),
              'figures': {s: summarise(v) for s, v in samples.items()},
              'runs': raw, 'failed_runs': {s: sum(1 for r in v if r.get('exit_code', 0) != 0)
                                            for s, v in raw.items() if v}}
    if result['figures'].get('record_cost'):
        result['figures']['record_cost'].update(
            pipeline.record_cost_shares(result['figures']['record_cost']))
    result['targets'] = {}
    for (s, f), t in TARGETS.items():
        if s in sections:
            summary = result['figures'].get(s, {}).get(f)
            result['targets'][f'{s}.{f}'] = {
                'target': t[2], 'median': summary and summary['median'],
                'worst_run_judged': f in WORST_CASE,
                'verdict': verdict(s, f, summary) if summary else 'not measured'}
    return result


def _log(text: str) -> None:
    print(f'[bench] {text}', file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parse_args(argv)
    args.argv = argv
    result = run(args)
    out_json = Path(args.json) if args.json else Path(result['out']) / 'bench.json'
    if args.compare:
        result['compare'] = {'against': str(args.compare), 'moved': compare(result, args.compare_data)}
    out_json.parent.mkdir(parents=True, exist_ok=True)
    out_json.write_text(json.dumps(result, indent=1))
    m = result['machine']
    print(f'machine: {m["nproc"]} x {m["cpu_model"]}, load {m["loadavg_start"][0]:.2f} at start, '
          f'{m["loadavg"][0]:.2f} at end, {m["date"]}')
    print(table(result))
    if 'compare' in result:
        moved = result['compare']['moved']
        print(f'\ncompared with {args.compare}: ' + ('no figure moved by more than 10 %' if not moved
                                                     else f'{len(moved)} moved by more than 10 %'))
        for line in moved:
            print(f'  {line}')
    if any(result['failed_runs'].values()):
        print(f'failed runs: {result["failed_runs"]} (see the runs in {out_json.parent})')
    print(f'written: {out_json}')
    return 0 if all(result['figures'].get(s) for s in result['runs']) else 1


if __name__ == '__main__':
    sys.exit(main())
