"""The Fig. 4 and Figs. 8/9 PNGs of a synthetic run: size, every panel titled and labelled,
and the curves' pixels where the run's data puts them (a broken transform, a missing or
misplaced curve fails)."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from ssm_analysis import figures
from ssm_analysis.kinematics import axle_positions
from ssm_analysis.raster_plot import rgb
from ssm_analysis.run import load_run
from bag_synth import Synth, write_synth_bag


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp('fig') / 'bag'
    write_synth_bag(d, Synth(steps=2500, v=2.0, drop_odom=()))
    return load_run(d)


def _ink_of(img, x, y, colour, reach=1):
    """Some pixel within ``reach`` px of (x, y) is ``colour`` over white, opacity >= 0.4."""
    x, y = int(round(float(x))), int(round(float(y)))
    ink = 255.0 - img[y - reach:y + reach + 1, x - reach:x + reach + 1].astype(float)
    full = 255.0 - np.array(colour, float)
    alpha = ink @ full / (full @ full)
    return bool(((alpha >= 0.4) & (np.linalg.norm(ink - alpha[..., None] * full, axis=-1) < 40)).any())


def _hits(img, panel, x, y, *colours) -> float:
    """Share of the points (x, y) drawn in one of ``colours``."""
    px, py = panel.to_px(x, y)
    return float(np.mean([any(_ink_of(img, a, b, c) for c in colours) for a, b in zip(px, py)]))


#: the rear axle's curve lies on the front's along the straights, drawn over it
AXLES = (rgb('tab:blue'), rgb('tab:green'))


def test_fig4_curves_are_where_the_data_is(run, tmp_path):
    fig = figures.fig4(run)
    path = fig.save(tmp_path / 'fig4.png')
    img = np.asarray(Image.open(path).convert('RGB'))
    assert img.shape == (990, 1320, 3)
    a, b, c, d = fig.panels
    assert [p.title[:3] for p in fig.panels] == ['(a)', '(b)', '(c)', '(d)']
    assert (b.xlabel, b.ylabel, c.ylabel, d.ylabel) == ('time [s]', 'speed [m/s]', 'angle [deg]',
                                                        'slip angle [deg]')
    front, _ = axle_positions(run.odom, run.l_f, run.l_r)
    k = np.arange(50, len(front), 97)
    assert _hits(img, a, front[k, 0], front[k, 1], *AXLES) > 0.9
    # rear steering: -0.4 rad in the curves, 0 on the straights; away from its steps
    t = run.joints.t_ns * 1e-9
    steer = run.joints.position['rear_steer'] * figures.DEG
    steady = np.flatnonzero((np.abs(np.diff(steer, prepend=steer[0])) == 0) &
                            (np.abs(np.diff(steer, append=steer[-1])) == 0))[::53]
    assert _hits(img, c, t[steady], steer[steady], rgb('tab:purple')) > 0.9
    # ... and not elsewhere: the same samples moved by a fifth of the panel are not purple
    assert _hits(img, c, t[steady], steer[steady] + 0.2 * (c.ylim[1] - c.ylim[0]),
                 rgb('tab:purple')) < 0.1
    assert c.ylim[0] < steer.min() and steer.max() < c.ylim[1]


def test_fig89_curves_are_where_the_data_is(run, tmp_path):
    fig = figures.mocap_figure(run)
    img = np.asarray(Image.open(fig.save(tmp_path / 'fig89.png')).convert('RGB'))
    assert img.shape == (990, 1320, 3)
    a, _, c, d = fig.panels
    mk = run.markers
    k = np.arange(10, len(mk.front), 37)
    assert _hits(img, a, mk.front[k, 0], mk.front[k, 1], *AXLES) > 0.9
    t = run.log['t_ns'] * 1e-9
    err = run.log['steer_error'] * figures.DEG
    k = np.arange(5, len(t), 11)
    assert _hits(img, d, t[k], err[k], rgb('tab:red')) > 0.9
    assert d.xlabel == 'time [s]' and d.ylabel == 'error [deg]'
