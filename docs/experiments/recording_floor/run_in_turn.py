"""Run lockstep graphs of several variants in turn and print each one's RTF ratio.

Session 12's runner (docs/BENCHMARK.md, "Session 12"). It is an experiment, not part of
the product. Each repetition runs every variant once, as a 12 s high-speed run with seed 1,
through ``ssm_bench.graph_run.run_graph``. The order is reversed every other repetition.
Each ratio is taken against the same repetition's ``bare`` run.

    python run_in_turn.py DURATION_S REPS '{"bare": ["--no-record"], "rec": []}' OUT_DIR \\
        [--env '{"lean": {"SSM_EXP_LEAN": "1"}}']

A variant is a name and the extra launcher arguments it runs with. ``--env`` adds
environment variables per variant: the ``SSM_EXP_*`` switches of ``variants.patch``.
The bench's ``ssm_bench.pipeline.runs_in_turn`` does the same turn, but it gives every run
one environment and drops a whole repetition when one run fails; hence this loop.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
from pathlib import Path

from ssm_bench import graph_run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('duration', type=float)
    ap.add_argument('reps', type=int)
    ap.add_argument('variants', type=json.loads, help='name -> extra launcher arguments; '
                    'one must be "bare" (the ratios are against it)')
    ap.add_argument('out', type=Path)
    ap.add_argument('--env', type=json.loads, default={}, help='name -> environment')
    args = ap.parse_args()
    if 'bare' not in args.variants:
        ap.error('one variant must be named "bare" (e.g. ["--no-record"])')
    print('load', os.getloadavg(), flush=True)
    ratios: dict[str, list[float]] = {name: [] for name in args.variants if name != 'bare'}
    for rep in range(args.reps):
        names = list(args.variants)
        rtf: dict[str, float] = {}
        for name in names if rep % 2 == 0 else names[::-1]:
            out = args.out / f'{name}-{rep}'
            shutil.rmtree(out, ignore_errors=True)
            r = graph_run.run_graph(out, args.duration, extra=args.variants[name],
                                    env=args.env.get(name))
            if r.get('exit_code') != 0:
                print(name, rep, 'FAILED', str(r.get('error', ''))[-400:], flush=True)
                continue
            sim = r.get('sim_s') or args.duration
            rtf[name] = r['rtf']
            print(name, rep, 'rtf', r['rtf'],
                  {k: round(v / sim, 3) for k, v in r['cpu_s'].items()},
                  'total', round(sum(r['cpu_s'].values()) / sim, 3), flush=True)
        for name in ratios:
            if name in rtf and 'bare' in rtf:
                ratios[name].append(rtf[name] / rtf['bare'])
    for name, xs in ratios.items():
        if xs:
            print(f'{name}: ratio to bare {statistics.median(xs):.3f} '
                  f'({min(xs):.3f}-{max(xs):.3f}), {len(xs)} repetitions')
    print('load', os.getloadavg(), flush=True)


if __name__ == '__main__':
    main()
