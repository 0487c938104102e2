"""``scripts/replay BAG``: the controller, open loop, on a recorded run; compared with the run.

    scripts/replay runs/latest                                  # recorded parameters: "identical"
    scripts/replay runs/latest --param controller.kp=0.6 --out runs/kp06

Writes into ``--out`` (default ``<run folder>/replay``): ``bag/`` (the replayed
``/ssm/controller/command``, ``log`` and ``state``, a bag like the recorder's),
``comparison.json`` (counts and statistics of the differences) and ``replay.png`` (recorded
vs replayed steering target and tape offset, and their differences). The summary line says
``identical`` when every replayed command and log record equals the recorded one byte for
byte. Open loop: see ``ssm_playback.replay``. Exit codes: 0 done (identical or not), 2 bad
input (a damaged bag with the repair hint, a bad ``--param``, an existing output bag).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ssm_bag import BagError, bag_dir_of, open_bag
from ssm_bag.writer import BagWriter, typestore
from ssm_common import raw_cdr
from ssm_common.params import flatten
from ssm_common.topics import TOPICS
from ssm_playback.replay import (COMMAND, LOG, STATE, ReplayError, ReplayOutput, build_params,
                                 parse_param_overrides, recorded_params, replay_bag)

STEER, ARM, DRIVE = 1, 0, 2  # indices of rear_steer, camera_arm, rear_drive in a command
OFFSET = 5  # tape_offset_px in a log record (ssm_controller.core.record.LOG_FIELDS)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='scripts/replay', description=__doc__.split('\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('bag', type=Path, help='run folder (holding bag/ and its parameter files) or bag')
    ap.add_argument('--param', action='append', default=[], metavar='controller.NAME=VALUE',
                    help='change a controller parameter from the recorded one, repeatable')
    ap.add_argument('--out', type=Path, help='output folder (default <run folder>/replay)')
    return ap.parse_args(argv)


def _positions(items: list[tuple[int, bytes]]) -> tuple[np.ndarray, np.ndarray]:
    """Stamps [ns] and position arrays (N, k) of JointState CDR bytes."""
    t = np.array([s for s, _ in items], dtype=np.int64)
    pos = [raw_cdr.read_joint_state(d).position for _, d in items]
    return t, np.array(pos, dtype=np.float64).reshape(len(items), -1)


def compare(recorded: list[tuple[int, bytes]], replayed: list[tuple[int, bytes]],
            fields: dict[str, int]) -> dict[str, Any]:
    """Counts of messages, of byte-identical ones, and per field the differences' statistics
    over the stamps both have (max, mean, RMS of |replayed - recorded|, how many differ)."""
    rec = dict(recorded)
    same = sum(1 for t, d in replayed if rec.get(t) == d)
    out: dict[str, Any] = {'recorded': len(recorded), 'replayed': len(replayed),
                           'identical': same, 'differ': len(replayed) - same,
                           'bit_identical': same == len(recorded) == len(replayed)}
    t_a, a = _positions(recorded)
    t_b, b = _positions(replayed)
    common, ia, ib = np.intersect1d(t_a, t_b, assume_unique=True, return_indices=True)
    out['common_stamps'] = int(len(common))
    for name, col in fields.items():
        if not len(common) or a.shape[1] <= col or b.shape[1] <= col:
            continue
        x, y = a[ia, col], b[ib, col]
        both_nan = np.isnan(x) & np.isnan(y)
        d = np.where(both_nan, 0.0, np.abs(y - x))
        finite = d[np.isfinite(d)]
        out[name] = {'differ': int(np.count_nonzero(d != 0) + np.count_nonzero(np.isnan(d))),
                     'max_abs': float(finite.max()) if len(finite) else None,
                     'mean_abs': float(finite.mean()) if len(finite) else None,
                     'rms': float(np.sqrt(np.mean(finite ** 2))) if len(finite) else None}
    return out


def write_bag(out_dir: Path, result: ReplayOutput) -> Path:
    """The replayed controller's topics as a bag (like the recorder's)."""
    with BagWriter(out_dir / 'bag') as w:
        cmd, log = w.add_topic(TOPICS[COMMAND]), w.add_topic(TOPICS[LOG])
        state = w.add_topic(TOPICS[STATE])
        ts = typestore()
        items = sorted([(t, 0, d) for t, d in result.commands] + [(t, 1, d) for t, d in result.logs]
                       + [(t, 2, s.encode()) for t, s in result.states], key=lambda i: (i[0], i[1]))
        for t, which, data in items:
            if which == 2:
                msg = ts.types['std_msgs/msg/String'](data=data.decode())
                w.write(state, t, bytes(ts.serialize_cdr(msg, 'std_msgs/msg/String')))
            else:
                w.write(cmd if which == 0 else log, t, data)
    return out_dir / 'bag'


def figure(path: Path, recorded: ReplayOutput, replayed: ReplayOutput, title: str) -> Path:
    """Recorded vs replayed steering target and tape offset, and their differences."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    tc_a, ca = _positions(recorded.commands)
    tc_b, cb = _positions(replayed.commands)
    tl_a, la = _positions(recorded.logs)
    tl_b, lb = _positions(replayed.logs)
    fig, ax = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    ax[0, 0].plot(tc_a * 1e-9, ca[:, STEER], label='recorded', lw=1.2)
    ax[0, 0].plot(tc_b * 1e-9, cb[:, STEER], '--', label='replayed', lw=1.0)
    ax[0, 0].set_ylabel('steering target [rad]')
    ax[0, 0].legend(loc='best')
    ax[1, 0].plot(tl_a * 1e-9, la[:, OFFSET], label='recorded', lw=1.2)
    ax[1, 0].plot(tl_b * 1e-9, lb[:, OFFSET], '--', label='replayed', lw=1.0)
    ax[1, 0].set_ylabel('tape offset [px]')
    ax[1, 0].set_xlabel('sim time [s]')
    for row, (ta, a, tb, b, col, unit) in enumerate(((tc_a, ca, tc_b, cb, STEER, 'rad'),
                                                     (tl_a, la, tl_b, lb, OFFSET, 'px'))):
        common, ia, ib = np.intersect1d(ta, tb, assume_unique=True, return_indices=True)
        ax[row, 1].plot(common * 1e-9, b[ib, col] - a[ia, col], lw=1.0, color='C3')
        ax[row, 1].set_ylabel(f'replayed - recorded [{unit}]')
    ax[1, 1].set_xlabel('sim time [s]')
    fig.suptitle(title + ' (open loop: the car did not react to the replayed commands)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def recorded_output(bag) -> ReplayOutput:
    """The recorded controller topics in the form of a replay's output."""
    out = ReplayOutput()
    out.commands = list(bag.read_raw(COMMAND))
    out.logs = list(bag.read_raw(LOG)) if LOG in bag.topics() else []
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``scripts/replay``."""
    args = parse_args(argv)
    try:
        bag_dir = bag_dir_of(args.bag)
        bag = open_bag(bag_dir)
        bag.require(COMMAND)
        run_dir = bag.path.parent
        values, used = recorded_params(run_dir)
        recorded = build_params(values)
        changes = parse_param_overrides(args.param)
        params = build_params({**values, **changes})
        out_dir = args.out or run_dir / 'replay'
        if (out_dir / 'bag').exists():
            raise ReplayError(f'{out_dir / "bag"} exists; choose another --out (nothing is '
                              f'overwritten)')
        result = replay_bag(bag, params)
        rec = recorded_output(bag)
        out_dir.mkdir(parents=True, exist_ok=True)
        write_bag(out_dir, result)
    except (BagError, ReplayError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    changed = {k: v for k, v in flatten(params).items() if flatten(recorded)[k] != v}
    cmp_cmd = compare(rec.commands, result.commands,
                      {'arm_target': ARM, 'steer_target': STEER, 'drive': DRIVE})
    cmp_log = compare(rec.logs, result.logs, {'tape_offset_px': OFFSET})
    identical = cmp_cmd['bit_identical'] and cmp_log['bit_identical']
    report = {'bag': str(bag.path), 'parameter_files': [str(p) for p in used],
              'changed_parameters': changed, 'identical': identical,
              'commands': cmp_cmd, 'log': cmp_log, 'refused_inputs': len(result.refused),
              'open_loop': True}
    (out_dir / 'comparison.json').write_text(json.dumps(report, indent=1))
    title = ('replay with ' + (', '.join(f'{k}={v}' for k, v in changed.items()) or
                               'the recorded parameters'))
    fig = figure(out_dir / 'replay.png', rec, result, title)
    if not used:
        print(f'warning: no {" / ".join(("scenario_params.yaml", "launch_overrides.yaml"))} '
              f'beside the bag in {run_dir}: replayed with the controller defaults',
              file=sys.stderr)
    diffs = ', '.join(f'{name} {cmp[name]["differ"]} (max {cmp[name]["max_abs"] or 0.0:.4g} '
                      f'{unit}, RMS {cmp[name]["rms"] or 0.0:.4g} {unit})'
                      for cmp, name, unit in ((cmp_cmd, 'arm_target', 'rad'),
                                              (cmp_cmd, 'steer_target', 'rad'),
                                              (cmp_cmd, 'drive', ''),
                                              (cmp_log, 'tape_offset_px', 'px'))
                      if name in cmp)
    verdict = ('identical: every command and log record equals the recorded one, byte for byte'
               if identical else
               f'{cmp_cmd["differ"]} of {cmp_cmd["replayed"]} commands differ (recorded '
               f'{cmp_cmd["recorded"]}), {cmp_log["differ"]} of {cmp_log["replayed"]} log '
               f'records; values that differ: {diffs}')
    print(f'replay of {bag.path}' + (f' with {title[12:]}' if changed else '') + f': {verdict}')
    print(f'wrote {out_dir / "bag"}, {out_dir / "comparison.json"}, {fig}')
    return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
