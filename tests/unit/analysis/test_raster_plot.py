"""ssm_analysis.raster_plot, the figures' renderer: ticks, pixels where the data puts them,
equal aspect, dashes, shaded spans, decimation that keeps every column's extent, PNG."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from ssm_analysis.raster_plot import (Figure, PlotError, decimate, nice_ticks, rgb,
                                      tick_label)

RED = rgb('tab:red')


def _near(img, x, y, colour, reach=1):
    """Some pixel within ``reach`` px of (x, y) is ``colour`` over white with an opacity of
    at least 0.4 (an antialiased line one pixel wide is nowhere fully opaque)."""
    x, y = int(round(float(x))), int(round(float(y)))
    ink = 255.0 - img[y - reach:y + reach + 1, x - reach:x + reach + 1].astype(float)
    full = 255.0 - np.array(colour, float)
    alpha = ink @ full / (full @ full)
    off = np.linalg.norm(ink - alpha[..., None] * full, axis=-1)
    return bool(((alpha >= 0.4) & (off < 40)).any())


@pytest.mark.parametrize('lo, hi, steps, want', [
    (0.0, 20.0, 9, [0, 2.5, 5, 7.5, 10, 12.5, 15, 17.5, 20]),
    (-1.07, 0.78, 9, [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75]),
    (-33.4, 6.7, 9, [-30, -25, -20, -15, -10, -5, 0, 5]),
    (1.47, 2.48, 9, [1.6, 1.8, 2.0, 2.2, 2.4]),
    (0.0, 1e-3, 5, [0, 2e-4, 4e-4, 6e-4, 8e-4, 1e-3]),
])
def test_ticks_are_matplotlibs_nice_steps(lo, hi, steps, want):
    ticks, _ = nice_ticks(lo, hi, steps)
    assert np.allclose(ticks, want)


def test_tick_labels():
    _, d = nice_ticks(0.0, 20.0, 9)
    assert d == 1 and tick_label(2.5, d) == '2.5'
    assert tick_label(-0.0001, 2) == '0.00' and tick_label(-0.25, 2) == '\u22120.25'
    assert nice_ticks(-33.4, 6.7, 9)[1] == 0


def test_a_line_is_drawn_where_its_data_is(tmp_path):
    fig = Figure(1, 1, figsize=(4, 3), dpi=100, title='t')
    p = fig.panels[0]
    x = np.linspace(0.0, 10.0, 5000)
    p.plot(x, np.sin(x), color='tab:red', label='sin')
    p.set(title='panel', xlabel='x [m]', ylabel='y [m]')
    img = fig.render()
    assert img.shape == (300, 400, 3)
    bl, bt, bw, bh = p.box
    assert 0 < bl < bl + bw <= 400 and 0 < bt < bt + bh <= 300
    for xv in np.linspace(0.3, 9.7, 15):
        px, py = p.to_px(xv, np.sin(xv))
        assert _near(img, px, py, RED), xv
        assert not _near(img, px, py - 0.3 * bh, RED, reach=0), xv  # nothing far off the curve
    assert p.xlim[0] < 0.0 < 10.0 < p.xlim[1] and p.ylim[0] < -1.0 < 1.0 < p.ylim[1]
    # the transform maps the limits onto the box's corners, y upwards
    assert np.allclose(p.to_px(p.xlim[0], p.ylim[0]), (bl, bt + bh))
    assert np.allclose(p.to_px(p.xlim[1], p.ylim[1]), (bl + bw, bt))
    path = fig.save(tmp_path / 'f.png')
    png = Image.open(path)
    assert png.size == (400, 300) and png.format == 'PNG'
    assert np.array_equal(np.asarray(png.convert('RGB')), img)


def test_equal_aspect_gives_one_scale_on_both_axes():
    fig = Figure(1, 1, figsize=(6, 3), dpi=100)
    p = fig.panels[0]
    t = np.linspace(0, 2 * np.pi, 400)
    p.plot(np.cos(t), np.sin(t))
    p.set_aspect('equal', adjustable='datalim')
    img = fig.render()
    sx = p.box[2] / (p.xlim[1] - p.xlim[0])
    sy = p.box[3] / (p.ylim[1] - p.ylim[0])
    assert sx == pytest.approx(sy, rel=1e-9)
    x0, y0 = p.to_px(0.0, 0.0)
    x1, _ = p.to_px(1.0, 0.0)
    _, y1 = p.to_px(0.0, 1.0)
    assert x1 - x0 == pytest.approx(y0 - y1, rel=1e-9)  # a circle stays round
    assert _near(img, x1, y0, rgb('tab:blue')) and _near(img, x0, y1, rgb('tab:blue'))


def test_dashes_alternate_and_spans_are_blended():
    fig = Figure(1, 1, figsize=(6, 3), dpi=100)
    p = fig.panels[0]
    p.plot([0.0, 10.0], [1.0, 1.0], color='k', lw=1.0, ls='--')
    p.plot([0.0, 10.0], [0.0, 0.0], color='k', lw=1.0)
    p.axvspan(4.0, 6.0, color='tab:red', alpha=0.25, label='span')
    img = fig.render().astype(int)
    x0, yd = p.to_px(0.0, 1.0)
    x1, ys = p.to_px(10.0, 0.0)

    def dark(y):  # columns with ink of the black line in the rows around y (data x 0..10)
        rows = img[int(round(float(y))) - 1:int(round(float(y))) + 2, int(x0) + 2:int(x1) - 2]
        return rows.sum(axis=2).min(axis=0) < 500

    assert dark(ys).all()  # solid
    runs = np.count_nonzero(np.diff(dark(yd).astype(int)) == 1)
    assert runs > 20 and 0.4 < dark(yd).mean() < 0.9  # dashed: many dashes, gaps between
    xm, ym = p.to_px(5.0, 0.5)
    want = 255 * 0.75 + np.array(RED) * 0.25
    assert np.abs(img[int(ym), int(xm)] - want).max() <= 2
    xo, _ = p.to_px(2.0, 0.5)
    assert (img[int(ym), int(xo)] >= 250).all()  # white outside the span


def test_decimation_keeps_each_pixel_columns_extent():
    rng = np.random.default_rng(3)
    px = np.sort(rng.uniform(0.0, 300.0, 20_000))
    py = 100 + 50 * np.sin(px / 7) + rng.normal(0, 3, px.size)
    kept = decimate(px, py)
    assert len(kept) <= 4 * 301 and len(kept) < px.size / 10
    col, kcol = np.floor(px).astype(int), np.floor(kept[:, 0]).astype(int)
    for c in range(0, 300, 7):
        assert py[col == c].min() == kept[kcol == c, 1].min()
        assert py[col == c].max() == kept[kcol == c, 1].max()
    assert kept[0].tolist() == [px[0], py[0]] and kept[-1].tolist() == [px[-1], py[-1]]
    loop = np.linspace(0, 20 * np.pi, 20_000)  # a path that is no function of x
    path = decimate(100 + 80 * np.cos(loop), 100 + 80 * np.sin(loop))
    length = 10 * 2 * np.pi * 80  # [px]: a vertex per half pixel travelled, no more
    assert len(path) <= 2 * length + 2 and np.hypot(*(path[1:] - path[:-1]).T).max() < 1.0


def test_bad_arguments_are_refused():
    p = Figure(1, 1).panels[0]
    with pytest.raises(PlotError, match='line style'):
        p.plot([0, 1], [0, 1], ls='-.')
    with pytest.raises(PlotError, match='colour'):
        p.plot([0, 1], [0, 1], color='tab:nope')
    with pytest.raises(PlotError, match='only "equal"'):
        p.set_aspect('auto')
