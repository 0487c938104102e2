"""Exhaustive byte-damage sweep over a synthetic bag (a tool, not collected by pytest).

Overwrites one byte at a time with 0x00 (every ``stride``-th offset between two fractions
of the file) and applies the fuzz test's rule to each damaged copy: refused with a named
BagError, repaired to an exact prefix, or harmless. The derandomized fuzz test samples 40
offsets per run; this checks them all, e.g. the summary section of a zstd bag:

    source scripts/lib/bootstrap.sh
    python tests/unit/faults/damage_sweep.py --compression zstd --start 0.8 --stop 1.0

Prints each offset that breaks the rule with its traceback, then a count; exit 1 if any.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1] / 'support')]

from test_truncation_fuzz import _check_outcome, _damaged  # noqa: E402
from bag_synth import Synth, messages_in, write_synth_bag  # noqa: E402

import ssm_bag as bag  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--compression', choices=('none', 'zstd'), default='zstd')
    ap.add_argument('--start', type=float, default=0.0, help='first offset, fraction of the file')
    ap.add_argument('--stop', type=float, default=1.0, help='last offset, fraction of the file')
    ap.add_argument('--stride', type=int, default=1, help='test every n-th offset (>= 1)')
    a = ap.parse_args(argv)
    if not 0.0 <= a.start < a.stop <= 1.0 or a.stride < 1:
        ap.error('need 0 <= --start < --stop <= 1 and --stride >= 1')
    work = Path(tempfile.mkdtemp(prefix='damage_sweep_'))
    try:
        src = work / 'src' / 'bag'
        write_synth_bag(src, Synth(steps=400, drop_odom=()), max_chunk_bytes=8192,
                        compression=a.compression)  # the fuzz test's source bag
        original, data = messages_in(src), (src / 'bag_0.mcap').read_bytes()
        n, failures, cases, t0 = len(data), 0, 0, time.monotonic()
        for at in range(int(a.start * n), min(int(a.stop * n), n), a.stride):
            if data[at] == 0:
                continue  # overwriting 0 with 0 changes nothing
            cases += 1
            damaged = data[:at] + b'\x00' + data[at + 1:]
            d = _damaged(work / 'case', damaged, src, True)
            try:
                if _check_outcome(d, original) == 'intact':
                    b = bag.open_bag(d)
                    assert b.verify() == sum(b.counts().values())
            except Exception:  # noqa: BLE001 (every break of the rule is reported)
                failures += 1
                print(f'offset {at} of {n}:', flush=True)
                traceback.print_exc()
        print(f'{cases} offsets of {n} ({a.compression}, {a.start:g}..{a.stop:g}, stride '
              f'{a.stride}): {failures} broke the rule, {time.monotonic() - t0:.0f} s')
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main())
