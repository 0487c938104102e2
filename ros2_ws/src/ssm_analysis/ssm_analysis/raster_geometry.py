"""Pixel geometry of ``ssm_analysis.raster_plot``: colours, tick steps and labels, min/max
decimation of a polyline to the pixel grid, dashes (see raster_plot for why it is
hand-written). Pure numpy."""
from __future__ import annotations

import math

import numpy as np

_TAB = {'blue': '1f77b4', 'orange': 'ff7f0e', 'green': '2ca02c', 'red': 'd62728',
        'purple': '9467bd', 'brown': '8c564b', 'pink': 'e377c2', 'gray': '7f7f7f',
        'olive': 'bcbd22', 'cyan': '17becf'}
GRID_RGB = (222, 222, 222)  # matplotlib's #b0b0b0 at lw 0.3, as it looks antialiased
#: dash patterns as (on, off) in multiples of the line width, matplotlib's scaled dashes
DASHES = {'--': (3.7, 1.6), ':': (1.0, 1.65)}


class PlotError(ValueError):
    """A plot call the renderer cannot draw (the message names the argument and allowed values)."""


def rgb(colour: str | tuple[int, int, int]) -> tuple[int, int, int]:
    """RGB 0-255 of 'tab:NAME', a grey level '0.0'..'1.0', 'k', 'w', '#rrggbb' or a tuple."""
    if isinstance(colour, tuple):
        return colour
    if colour.startswith('tab:') and colour[4:] in _TAB:
        colour = '#' + _TAB[colour[4:]]
    if colour in ('k', 'black'):
        return (0, 0, 0)
    if colour in ('w', 'white'):
        return (255, 255, 255)
    if colour.startswith('#') and len(colour) == 7:
        return tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]
    try:
        level = float(colour)
    except ValueError:
        level = -1.0
    if 0.0 <= level <= 1.0:
        g = round(level * 255)
        return (g, g, g)
    raise PlotError(f'colour {colour!r}: use tab:{"/".join(_TAB)}, a grey level "0".."1", '
                    f'k, w or #rrggbb')


def nice_ticks(lo: float, hi: float, max_steps: int) -> tuple[np.ndarray, int]:
    """Tick values inside [lo, hi] at the smallest step of 1, 2, 2.5 or 5 x 10^k that splits
    the range into at most ``max_steps`` (matplotlib's MaxNLocator), and the decimals their
    labels need."""
    span = hi - lo
    raw = span / max(1, max_steps)
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw * (1 - 1e-9))
    first = math.ceil(lo / step - 1e-9)
    ticks = np.arange(first, math.floor(hi / step + 1e-9) + 1) * step
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    if abs(step / 10.0 ** -decimals - round(step / 10.0 ** -decimals)) > 1e-6:
        decimals += 1
    return ticks, decimals


def tick_label(value: float, decimals: int) -> str:
    """A tick label as matplotlib writes it (Unicode minus, no '-0')."""
    text = f'{value:.{decimals}f}'
    if float(text) == 0.0:
        text = text.lstrip('-')
    return text.replace('-', '\u2212')


def decimate(px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """(N, 2) pixel vertices that draw like the given ones: for x non-decreasing the first,
    lowest, highest and last vertex of each pixel column, else every vertex at least half a
    pixel from the previous one kept."""
    if px.size < 4:
        return np.stack([px, py], axis=1)
    if np.all(np.diff(px) >= 0):
        col = np.floor(px).astype(np.int64)
        starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
        if starts.size * 4 >= px.size:
            return np.stack([px, py], axis=1)
        ends = np.r_[starts[1:], px.size] - 1
        group = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, px.size]))
        index = np.arange(px.size)
        keep = np.zeros(px.size, bool)
        keep[starts] = keep[ends] = True
        for extreme in (np.minimum, np.maximum):  # first lowest and first highest vertex
            at = extreme.reduceat(py, starts)[group] == py
            keep[np.minimum.reduceat(np.where(at, index, px.size), starts)] = True
    else:
        step = np.hypot(np.diff(px), np.diff(py))
        travelled = np.concatenate([[0.0], np.cumsum(step)])
        cell = np.floor(travelled / 0.5)
        keep = np.r_[True, cell[1:] != cell[:-1]]
        keep[-1] = True
    return np.stack([px[keep], py[keep]], axis=1)


def dash_runs(pts: np.ndarray, on: float, off: float) -> list[np.ndarray]:
    """The 'on' pieces of a dashed polyline (pixel vertices, dash lengths in px), as int32
    vertices in 1/16 px for ``cv2.polylines(..., shift=4)``."""
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return [fixed_point(pts)]
    fine = np.arange(0.0, s[-1], min(0.5, on / 2))  # resample so every dash has vertices
    xy = fixed_point(np.stack([np.interp(fine, s, pts[:, 0]), np.interp(fine, s, pts[:, 1])],
                              axis=1))
    lit = (fine % (on + off)) < on
    edges = np.flatnonzero(np.diff(np.r_[0, lit.astype(np.int8), 0]))
    pieces = np.split(xy, edges)[1::2]  # views: off, on, off, on, ...
    return [p for p in pieces if len(p) > 1]


def fixed_point(pts: np.ndarray) -> np.ndarray:
    """Pixel vertices as int32 in 1/16 px (``shift=4``)."""
    return np.round(pts * 16).astype(np.int32)
