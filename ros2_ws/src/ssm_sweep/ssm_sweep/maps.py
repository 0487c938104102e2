"""Stability maps of a sweep (maps/*.png), drawn from results rows.

* two varying axes: ``stability_map.png``, a heat map of the criterion's quantity (largest
  front-axle error after the skipped laps) per cell, a marker per status, and the
  stable/unstable boundary (the 0.5 contour of "every seed of the cell is stable");
* one varying axis: ``line.png``, that quantity against the axis with the threshold;
* a speed axis among two: ``critical_speed.png``, the highest stable speed against the other
  axis (and, for ``look_ahead``, the arm length L, against L / wheelbase on a second scale).

A together group is drawn along its first key. Several seeds: a cell is stable when every
seed is; its colour is the worst seed's error. More than two varying axes: no map.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ssm_sweep import keys  # noqa: E402
from ssm_sweep.spec import SweepSpec  # noqa: E402

MARKERS = {'stable': ('o', 'tab:green'), 'unstable': ('x', 'tab:red'),
           'lost_tape': ('v', 'black'), 'diverged': ('s', 'tab:purple'), 'error': ('*', 'tab:gray')}
ORDER = ('error', 'diverged', 'lost_tape', 'unstable', 'stable')  # worst first


def _axes(spec: SweepSpec) -> list[int]:
    return [i for i, vals in enumerate(spec.axis_values) if len(vals) > 1]


def _label(spec: SweepSpec, i: int) -> str:
    names = spec.axes[i]
    extra = f' (with {", ".join(names[1:])})' if len(names) > 1 else ''
    return keys.axis_label(names[0]) + extra


def _cells(spec: SweepSpec, rows: list[dict[str, Any]], axes: list[int]):
    """Per cell of the varying axes: worst status, worst criterion value."""
    cells: dict[tuple, tuple[str, float]] = {}
    for r in rows:
        key = tuple(r['values'][spec.axes[i][0]] for i in axes)
        v = r.get('front_max_window')
        v = np.nan if v is None else float(v)
        st = r['status']
        if key in cells:
            old_st, old_v = cells[key]
            st = min(st, old_st, key=ORDER.index)
            v = np.nanmax([v, old_v]) if np.isfinite([v, old_v]).any() else np.nan
        cells[key] = (st, v)
    return cells


def _edges(v: np.ndarray) -> np.ndarray:
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def draw(spec: SweepSpec, rows: list[dict[str, Any]], out_dir: Path,
         wheelbase: float | None = None) -> list[Path]:
    """Write the maps that the sweep's shape allows; returns their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    axes = _axes(spec)
    if not rows or not 1 <= len(axes) <= 2:
        return []
    cells = _cells(spec, rows, axes)
    threshold = spec.stability.max_front_error
    written = []
    if len(axes) == 1:
        xs = sorted(k[0] for k in cells)
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ys = [cells[(x,)][1] for x in xs]
        ax.plot(xs, np.array(ys) * 1000.0, '-', color='0.6')
        for x in xs:
            st, v = cells[(x,)]
            m, c = MARKERS[st]
            ax.plot([x], [v * 1000.0 if np.isfinite(v) else 0.0], m, color=c, label=st)
        ax.axhline(threshold * 1000.0, color='tab:red', ls='--', lw=1, label='threshold')
        ax.set_xlabel(_label(spec, axes[0]))
        ax.set_ylabel('max front-axle error after lap %d [mm]' % spec.stability.skip_laps)
        _legend(ax)
        written.append(_save(fig, out_dir / 'line.png'))
        return written
    xi, yi = axes
    xs = np.array(sorted({k[0] for k in cells}), dtype=float)
    ys = np.array(sorted({k[1] for k in cells}), dtype=float)
    err = np.full((len(ys), len(xs)), np.nan)
    ok = np.zeros((len(ys), len(xs)))
    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    for (x, y), (st, v) in cells.items():
        i, j = int(np.searchsorted(ys, y)), int(np.searchsorted(xs, x))
        err[i, j] = v * 1000.0
        ok[i, j] = st == 'stable'
    mesh = ax.pcolormesh(_edges(xs), _edges(ys), err, cmap='viridis', shading='flat',
                         vmin=0.0, vmax=max(3 * threshold * 1000.0, 1.0))
    fig.colorbar(mesh, ax=ax, label=f'max front-axle error after lap {spec.stability.skip_laps} [mm]')
    for (x, y), (st, _v) in cells.items():
        m, c = MARKERS[st]
        ax.plot([x], [y], m, color=c if st != 'stable' else 'white', ms=6, mec='k', mew=0.6,
                label=st)
    if 0 < ok.sum() < ok.size and len(xs) > 1 and len(ys) > 1:
        ax.contour(xs, ys, ok, levels=[0.5], colors='tab:red', linewidths=2)
        ax.plot([], [], color='tab:red', lw=2, label='stable/unstable boundary')
    ax.set_xlabel(_label(spec, xi))
    ax.set_ylabel(_label(spec, yi))
    ax.set_title(f'stability map ({len(rows)} runs, stable: front error <= {threshold * 1000:g} mm)')
    _legend(ax, outside=True)
    written.append(_save(fig, out_dir / 'stability_map.png'))
    speed = [i for i in axes if keys.speed_axes([spec.axes[i][0]])]
    if len(speed) == 1:
        written.append(_critical(spec, cells, axes, speed[0], out_dir, wheelbase))
    return written


def critical_speeds(cells: dict, axes: list[int], speed_axis: int) -> dict[float, float | None]:
    """Other-axis value -> highest speed value whose cell is stable (None: none stable)."""
    s = axes.index(speed_axis)
    o = 1 - s
    out: dict[float, float | None] = {}
    for key, (st, _v) in cells.items():
        other = key[o]
        out.setdefault(other, None)
        if st == 'stable' and (out[other] is None or key[s] > out[other]):
            out[other] = key[s]
    return dict(sorted(out.items()))


def _critical(spec: SweepSpec, cells: dict, axes: list[int], speed_axis: int, out_dir: Path,
              wheelbase: float | None) -> Path:
    crit = critical_speeds(cells, axes, speed_axis)
    other = axes[1 - axes.index(speed_axis)]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    xs = [x for x, v in crit.items() if v is not None]
    ax.plot(xs, [crit[x] for x in xs], 'o-', color='tab:blue', label='highest stable speed')
    none = [x for x, v in crit.items() if v is None]
    if none:
        lo = min(k[axes.index(speed_axis)] for k in cells)
        ax.plot(none, [lo] * len(none), 'v', color='black', label='no stable speed')
    top = max(k[axes.index(speed_axis)] for k in cells)
    ax.axhline(top, color='0.6', ls=':', lw=1, label='top of the swept range')
    ax.set_xlabel(_label(spec, other))
    ax.set_ylabel('critical ' + _label(spec, speed_axis))
    if spec.axes[other][0] == 'look_ahead' and wheelbase:
        sec = ax.secondary_xaxis('top', functions=(lambda x: x / wheelbase, lambda r: r * wheelbase))
        sec.set_xlabel('L / wheelbase [-]')
    _legend(ax)
    return _save(fig, out_dir / 'critical_speed.png')


def _legend(ax, outside: bool = False) -> None:
    handles, labels = ax.get_legend_handles_labels()
    seen: dict[str, Any] = {}
    for h, lab in zip(handles, labels):
        seen.setdefault(lab, h)
    if outside:
        ax.legend(seen.values(), seen.keys(), fontsize=7, loc='upper left',
                  bbox_to_anchor=(0.0, -0.14), ncol=3, frameon=False)
    else:
        ax.legend(seen.values(), seen.keys(), fontsize=7)


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
