"""Tyre forces against their friction limits, from the bags of one or more runs.

    python -m ssm_analysis.tyre_figure BAG [BAG ...] --out FIGURE.png [--label NAME ...]

Reads ``/ssm/vehicle/odom`` and ``/ssm/vehicle/tyre_state`` (with the channels
``front_normal_load``, ``rear_normal_load``, ``front_friction_limit``, ``rear_friction_limit``
of issue 14) and draws, one colour per run: (a) the axle trajectories, (b) the front and
rear slip angles, (c) and (d) the front and rear lateral force over the limit the model
reports for that instant (1 = at the limit). Prints one line per run with the largest
ratio, the steps above the limit, and the largest force over mu x normal load for the
Table 3 grip coefficient 0.9 (the Coulomb limit the paper's trigger uses).

Exit codes: 0 written; 2 bad input (missing bag, a bag without those channels).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ssm_analysis import figures
from ssm_analysis.kinematics import axle_positions
from ssm_analysis.run import Run, load_run
from ssm_bag.errors import BagError

COLOURS = ('tab:blue', 'tab:red', 'tab:green', 'tab:purple')
NEEDED = ('front_slip_angle', 'rear_slip_angle', 'front_lateral_force', 'rear_lateral_force',
          'front_normal_load', 'rear_normal_load', 'front_friction_limit', 'rear_friction_limit')
COULOMB_MU = 0.9
"""Grip coefficient of Table 3 case 1, for the 'over 0.9 W' figure."""


class TyreFigureError(ValueError):
    """A bag cannot be drawn (the message names the bag and what is missing)."""


def tyre_channels(run: Run) -> dict[str, np.ndarray]:
    """The tyre_state channels the figure needs (raises TyreFigureError naming the missing)."""
    tyre = run.tyre
    if tyre is None:
        raise TyreFigureError(f'{run.path}: no /ssm/vehicle/tyre_state messages')
    missing = [n for n in NEEDED if n not in tyre]
    if missing:
        raise TyreFigureError(f'{run.path}: /ssm/vehicle/tyre_state lacks {", ".join(missing)} '
                              '(a bag recorded before issue 14); record it again')
    if run.odom is None:
        raise TyreFigureError(f'{run.path}: no /ssm/vehicle/odom messages')
    return tyre


def summary(run: Run) -> dict[str, float]:
    """Largest |force| / limit per axle, steps above the limit, largest |force| / (0.9 W)."""
    t = tyre_channels(run)
    out: dict[str, float] = {}
    for axle in ('front', 'rear'):
        force = np.abs(t[f'{axle}_lateral_force'])
        ratio = force / t[f'{axle}_friction_limit']
        coulomb = force / (COULOMB_MU * t[f'{axle}_normal_load'])
        out[f'{axle}_max_ratio'] = float(np.max(ratio))
        out[f'{axle}_steps_over_limit'] = int(np.sum(ratio > 1.0))
        out[f'{axle}_max_over_0.9W'] = float(np.max(coulomb))
        out[f'{axle}_steps_over_0.9W'] = int(np.sum(coulomb > 1.0))
        out[f'{axle}_peak_slip_deg'] = float(np.degrees(np.max(np.abs(t[f'{axle}_slip_angle']))))
    return out


def draw(runs: list[Run], path: Path) -> Path:
    """Write the 2x2 PNG of ``runs`` to ``path``."""
    fig, axes = figures.new_figure('tyre forces against their limits')
    a, b, c, d = axes
    figures.draw_course(a, runs[0].course)
    for i, run in enumerate(runs):
        colour = COLOURS[i % len(COLOURS)]
        t = tyre_channels(run)
        front, rear = axle_positions(run.odom, run.l_f, run.l_r)
        a.plot(front[:, 0], front[:, 1], color=colour, lw=0.8, label=f'{run.name}: front axle')
        a.plot(rear[:, 0], rear[:, 1], color=colour, lw=0.8, ls=':', label=f'{run.name}: rear axle')
        ts = t['t_ns'] * 1e-9
        b.plot(ts, np.degrees(t['front_slip_angle']), color=colour, lw=0.7,
               label=f'{run.name}: front')
        b.plot(ts, np.degrees(t['rear_slip_angle']), color=colour, lw=0.7, ls=':',
               label=f'{run.name}: rear')
        for ax, axle in ((c, 'front'), (d, 'rear')):
            ax.plot(ts, np.abs(t[f'{axle}_lateral_force']) / t[f'{axle}_friction_limit'],
                    color=colour, lw=0.7, label=f'{run.name}: |U| / limit')
            ax.plot(ts, np.abs(t[f'{axle}_lateral_force']) / (COULOMB_MU * t[f'{axle}_normal_load']),
                    color=colour, lw=0.5, ls=':', label=f'{run.name}: |U| / (0.9 W)')
    a.set_title('(a) axle trajectories')
    b.set_title('(b) slip angles')
    b.set_xlabel('t [s]')
    b.set_ylabel('slip angle [deg]')
    for ax, axle in ((c, 'front'), (d, 'rear')):
        ax.axhline(1.0, color='k', lw=0.6)
        ax.set_title(f'({"c" if axle == "front" else "d"}) {axle} lateral force over its limit')
        ax.set_xlabel('t [s]')
        ax.set_ylabel('ratio [-]')
    return figures.finish(fig, axes, path)


def main(argv: list[str] | None = None) -> int:
    """Entry point: load the bags, print the summaries, write the figure."""
    ap = argparse.ArgumentParser(prog='python -m ssm_analysis.tyre_figure',
                                 description=__doc__.split('\n')[0])
    ap.add_argument('bags', type=Path, nargs='+', help='bag directories (or run folders)')
    ap.add_argument('--out', type=Path, required=True, help='PNG file to write')
    ap.add_argument('--label', action='append', metavar='NAME',
                    help='name of a run in the legend, once per bag in order')
    args = ap.parse_args(argv)
    if args.label and len(args.label) != len(args.bags):
        ap.error(f'{len(args.label)} --label for {len(args.bags)} bags; give one per bag, in order')
    try:
        runs = [load_run(b / 'bag' if (b / 'bag').is_dir() else b) for b in args.bags]
        for run, label in zip(runs, args.label or []):
            run.name = label
        for run in runs:
            s = summary(run)
            print(f'{run.name}: ' + ', '.join(f'{k} {v:.3f}' if isinstance(v, float) else f'{k} {v}'
                                              for k, v in s.items()))
        args.out.parent.mkdir(parents=True, exist_ok=True)
        draw(runs, args.out)
    except (BagError, TyreFigureError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
