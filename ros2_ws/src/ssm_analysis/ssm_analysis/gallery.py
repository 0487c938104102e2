"""``python -m ssm_analysis.gallery OUT.png BAG[=TITLE] ...``: axle trajectories of several
runs side by side, each drawn on its own course (from its bag's metadata), with its front
axle's largest and RMS distance to the centreline in the title. Made for docs/COURSES.md.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ssm_analysis import metrics
from ssm_analysis.figures import draw_course
from ssm_analysis.kinematics import axle_positions
from ssm_analysis.raster_plot import Figure
from ssm_analysis.run import load_run
from ssm_bag.reader import bag_dir_of


def save_gallery(runs: list[tuple[Path, str]], path: Path, columns: int = 3) -> Path:
    """One panel per (bag directory, title); write ``path`` (PNG)."""
    rows = math.ceil(len(runs) / columns)
    fig = Figure(rows, columns, figsize=(5 * columns, 4.25 * rows), dpi=90)
    flat = fig.panels
    for ax, (bag, title) in zip(flat, runs):
        run = load_run(bag)
        o = metrics.compute(run)['overall'] or {}
        draw_course(ax, run.course)
        if run.odom is not None:
            front, rear = axle_positions(run.odom, run.l_f, run.l_r)
            ax.plot(front[:, 0], front[:, 1], lw=1, color='tab:blue', label='front axle')
            ax.plot(rear[:, 0], rear[:, 1], lw=1, color='tab:green', label='rear axle')
        if o.get('front_max') is not None:
            title += f'\nfront max |d| {o["front_max"] * 1e3:.0f} mm, RMS {o["front_rms"] * 1e3:.1f} mm'
        ax.set_title(title, fontsize=9)
        ax.legend_loc = 'center'
    for ax in flat[len(runs):]:
        ax.axis('off')
    return fig.save(path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m ssm_analysis.gallery', description=__doc__.split('\n')[0])
    ap.add_argument('out', type=Path, help='PNG to write')
    ap.add_argument('runs', nargs='+', metavar='BAG[=TITLE]', help='bag directory or run folder')
    args = ap.parse_args(argv)
    runs = []
    for item in args.runs:
        bag, _, title = item.partition('=')
        runs.append((bag_dir_of(Path(bag)), title or Path(bag).name))
    save_gallery(runs, args.out)
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
