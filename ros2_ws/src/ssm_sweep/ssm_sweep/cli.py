"""``./scripts/sweep SPEC [--out DIR] [--workers N] [--scheduler ADDRESS] [--resume] [--graph]
[--quiet] [--yes]``: run a design-space sweep and draw its stability maps (docs/SWEEPS.md).

Exit codes: 0 every point ran (whatever their status); 2 bad input (spec, unreachable
scheduler, an output folder that holds another sweep), nothing started; 130 / 143 stopped by
SIGINT / SIGTERM, every finished point kept (``--resume`` runs the rest).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import TextIO

from ssm_common.cli_exit import run_main
from ssm_sweep.address import probe
from ssm_sweep.errors import EngineError, SpecError

# engine, maps, outputs and spec load numpy, matplotlib, the graph's cores: imported in
# main() after the scheduler answered, so an unreachable one is named within seconds

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 2, 130
PLAIN_PERIOD_S = 5.0


class Progress:
    """One progress line: done/total, failures, ETA; a plain line every few seconds when the
    stream is not a terminal; nothing when quiet."""

    def __init__(self, stream: TextIO, quiet: bool, already: int = 0) -> None:
        self.stream, self.quiet = stream, quiet
        self.tty = stream.isatty()
        self.t0 = time.monotonic()
        self.last = -1e9
        self.already = already

    def __call__(self, done: int, failed: int, total: int) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        final = done == total
        if not self.tty and not final and now - self.last < PLAIN_PERIOD_S:
            return
        self.last = now
        rate = done / (now - self.t0) if done else 0.0
        eta = f'{(total - done) / rate:.0f} s' if rate > 0 and not final else ('-' if not final else '0 s')
        text = (f'sweep: {done}/{total} points done ({self.already} from before), '
                f'{failed} errors, ETA {eta}')
        if self.tty:
            self.stream.write('\r' + text.ljust(78) + ('\n' if final else ''))
        else:
            self.stream.write(text + '\n')
        self.stream.flush()


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='scripts/sweep', description=__doc__.splitlines()[0])
    ap.add_argument('spec', nargs='?', help='a bundled sweep name or a spec .yaml file')
    ap.add_argument('--out', help='output folder (default sweeps/<timestamp>/)')
    ap.add_argument('--workers', type=int, default=os.cpu_count() or 1,
                    help='local worker processes (default: one per core)')
    ap.add_argument('--scheduler', help='address of an existing Dask scheduler, tcp://HOST:PORT')
    ap.add_argument('--resume', action='store_true', help='run only the points OUT lacks')
    ap.add_argument('--graph', action='store_true',
                    help='run each point as the five-process graph with a bag (slow; spot checks)')
    ap.add_argument('--quiet', action='store_true', help='no progress line')
    ap.add_argument('--yes', action='store_true', help='run more than max_points points')
    ap.add_argument('--list', action='store_true', help='print the bundled sweeps and exit')
    return ap.parse_args(argv)


def default_out() -> Path:
    return Path('sweeps') / datetime.now(timezone.utc).strftime('%Y%m%d-%H%M%S')


def check_out(out: Path, sweep, resume: bool) -> None:
    """Refuse to mix two sweeps in one folder, or to resume a folder of another spec."""
    record = out / 'sweep.json'
    if not record.is_file():
        if resume:
            raise SpecError(f'--resume: {out} holds no sweep (no sweep.json); run without --resume')
        return
    if not resume:
        raise SpecError(f'{out} already holds a sweep; pass --resume to finish it, or another --out')
    old = json.loads(record.read_text()).get('spec')
    if old != sweep.raw:
        raise SpecError(f'--resume: {out} holds a sweep of another spec; give the same spec or '
                        f'another --out')


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.scheduler:
        try:
            probe(args.scheduler)
        except EngineError as exc:
            print(f'error: {exc}', file=sys.stderr)
            return EXIT_BAD_INPUT
    from ssm_sweep import engine, maps, outputs, spec as specmod
    if args.list:
        for name in specmod.available():
            first = (specmod.sweep_dir() / f'{name}.yaml').read_text().splitlines()[0]
            print(f'{name:20s} {first.lstrip("# ")}')
        return EXIT_OK
    if not args.spec:
        print('error: give a sweep spec (a bundled name, see --list, or a .yaml file)', file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.workers < 1:
        print(f'error: --workers {args.workers}: expected a whole number >= 1', file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        sweep = specmod.load(args.spec, allow_many=args.yes)
        out = Path(args.out) if args.out else default_out()
        check_out(out, sweep, args.resume)
    except SpecError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT
    todo = [p for p in sweep.points if not engine.is_done(out, p)]
    mode = 'graph' if args.graph else 'headless'
    client = cluster = None
    if todo:
        try:
            client, cluster = engine.connect(args.scheduler, args.workers)
        except EngineError as exc:
            print(f'error: {exc}', file=sys.stderr)
            return EXIT_BAD_INPUT
    out.mkdir(parents=True, exist_ok=True)
    info = engine.describe(client, cluster) if client else None
    engine_doc = dataclasses.asdict(info) if info else {
        'kind': 'cluster' if args.scheduler else 'local', 'address': args.scheduler, 'workers': []}
    _write(out, sweep, engine_doc, complete=False, wall_s=0.0, mode=mode)
    progress = Progress(sys.stderr, args.quiet, len(sweep.points) - len(todo))
    outcome = None
    if todo:
        outcome = engine.run_points(todo, sweep.stability, out, client=client, cluster=cluster,
                                    graph=args.graph, on_progress=progress)
        engine_doc = dataclasses.asdict(outcome.engine)
    rows = outputs.load_results(out, sweep)
    complete = len(rows) == len(sweep.points)
    _write(out, sweep, engine_doc, complete=complete,
           wall_s=outcome.wall_s if outcome else 0.0, mode=mode, rows=rows)
    wheelbase = sum(getattr(sweep.points[0].resolved['vehicle_sim'].vehicle, a) for a in ('l_f', 'l_r'))
    drawn = maps.draw(sweep, rows, out / 'maps', wheelbase=wheelbase)
    counts = {s: sum(r['status'] == s for r in rows) for s in ('stable', 'unstable', 'lost_tape',
                                                             'diverged', 'error')}
    summary = ', '.join(f'{n} {s}' for s, n in counts.items() if n)
    print(f'sweep {out}: {len(rows)}/{len(sweep.points)} points ({summary or "none"}); '
          f'results.csv, {len(drawn)} maps')
    if outcome is not None and outcome.interrupted:
        print(f'interrupted: {len(rows)} of {len(sweep.points)} points kept; finish with '
              f'./scripts/sweep {args.spec} --out {out} --resume', file=sys.stderr)
        return engine.interrupt_code() or EXIT_INTERRUPTED
    return EXIT_OK


def _write(out: Path, sweep, engine_doc: dict, *, complete: bool,
           wall_s: float, mode: str, rows: list | None = None) -> None:
    from ssm_sweep import engine, outputs
    rows = rows if rows is not None else outputs.load_results(out, sweep)
    engine._atomic(out / 'results.csv', outputs.results_csv(sweep, rows))
    engine._atomic(out / 'timings.csv', outputs.timings_csv(out, sweep))
    engine._atomic(out / 'sweep.json', outputs.sweep_json(sweep, rows, engine=engine_doc,
                                                          complete=complete, wall_s=wall_s,
                                                          mode=mode))


if __name__ == '__main__':
    sys.exit(run_main(main))
