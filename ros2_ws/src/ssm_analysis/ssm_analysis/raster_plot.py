"""A small raster plot renderer for the analysis' PNG figures: panels of lines, shaded spans
and horizontal lines with axes, ticks, tick labels, axis labels, titles, grids and legends.

Hand-written instead of matplotlib for the speed target of issue 17 (``scripts/analyze`` of
a 20 s bag, metrics and both 2x2 figures, in 2 s wall and 10x faster than ``b4ffca8``, whose
whole command takes ~8.5 CPU s): measured on the 2-core machine (``time.process_time`` in
one process, 2026-12-18), importing ``matplotlib.figure`` + ``backend_agg`` costs 0.44 CPU s
and the cheapest possible 2x2 figure (one two-point line per axes, ``Figure.savefig`` to
PNG) 0.20 CPU s each, so matplotlib alone would take 0.84 of the ~0.85 CPU s the whole
command may spend; the figures with their data and legends took 0.93 + 0.76 s. This module
draws one in ~0.085 CPU s, PNG included: lines with OpenCV (``cv2.polylines``,
antialiased, 1/16 px vertices, after min/max decimation to the pixel columns so that a
20 000-sample curve costs ~2000 vertices and looks the same), text with Pillow's FreeType
binding in matplotlib's own DejaVu Sans (found without importing matplotlib), PNG by
OpenCV. Both libraries are pinned dependencies. Figures in docs/BENCHMARK.md (issue 17).

The API follows matplotlib's names (``Panel.plot(x, y, color=, lw=, ls=, label=)``,
``axvspan``, ``axhline``, ``set``, ``set_aspect('equal')``), so the figure code reads the
same. Sizes are in points at the figure's ``dpi`` (1 pt = dpi / 72 px).
"""
from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ssm_analysis.raster_geometry import (DASHES, GRID_RGB, PlotError, dash_runs, decimate,
                                          fixed_point, nice_ticks, rgb, tick_label)

__all__ = ['Figure', 'Panel', 'PlotError', 'decimate', 'font', 'nice_ticks', 'rgb', 'tick_label']

@lru_cache(maxsize=None)
def font(size_px: int) -> ImageFont.FreeTypeFont:
    """DejaVu Sans (matplotlib's default font, from its mpl-data) at ``size_px`` pixels."""
    spec = importlib.util.find_spec('matplotlib')
    root = Path(next(iter(spec.submodule_search_locations)))  # type: ignore[union-attr]
    return ImageFont.truetype(str(root / 'mpl-data' / 'fonts' / 'ttf' / 'DejaVuSans.ttf'), size_px)


@dataclass
class _Line:
    x: np.ndarray
    y: np.ndarray
    colour: tuple[int, int, int]
    lw: float
    ls: str
    label: str | None


@dataclass
class _Span:
    x0: float
    x1: float
    colour: tuple[int, int, int]
    alpha: float
    label: str | None


@dataclass
class Panel:
    """One axes: add lines and spans, set labels; the Figure lays it out and draws it."""
    lines: list[_Line] = field(default_factory=list)
    spans: list[_Span] = field(default_factory=list)
    hlines: list[tuple[float, tuple[int, int, int], float]] = field(default_factory=list)
    title: str = ''
    title_pt: float = 12.0
    xlabel: str = ''
    ylabel: str = ''
    equal: bool = False
    visible: bool = True
    legend_loc: str = 'best'
    #: set by Figure.render: axes box [px] and data limits
    box: tuple[int, int, int, int] = (0, 0, 1, 1)
    xlim: tuple[float, float] = (0.0, 1.0)
    ylim: tuple[float, float] = (0.0, 1.0)

    def plot(self, x, y, color='tab:blue', lw: float = 1.0, ls: str = '-',
             label: str | None = None) -> None:
        """A polyline through (x, y); non-finite samples break it. ``ls`` '-', '--' or ':'."""
        if ls not in ('-', '--', ':'):
            raise PlotError(f'line style {ls!r}: use "-", "--" or ":"')
        self.lines.append(_Line(np.asarray(x, float), np.asarray(y, float), rgb(color), lw, ls,
                                label))

    def axvspan(self, x0: float, x1: float, color='tab:red', alpha: float = 0.25,
                label: str | None = None, **_unused) -> None:
        """A shaded band over the panel's full height from x0 to x1."""
        self.spans.append(_Span(float(x0), float(x1), rgb(color), alpha, label))

    def axhline(self, y: float, color='k', lw: float = 1.0) -> None:
        """A horizontal line across the panel at y."""
        self.hlines.append((float(y), rgb(color), lw))

    def set(self, title: str | None = None, xlabel: str | None = None,
            ylabel: str | None = None) -> None:
        """Title and axis labels (those given)."""
        self.title = self.title if title is None else title
        self.xlabel = self.xlabel if xlabel is None else xlabel
        self.ylabel = self.ylabel if ylabel is None else ylabel

    def set_title(self, title: str, fontsize: float = 12.0) -> None:
        self.title, self.title_pt = title, fontsize

    def set_xlabel(self, text: str) -> None:
        self.xlabel = text

    def set_ylabel(self, text: str) -> None:
        self.ylabel = text

    def set_aspect(self, aspect: str, adjustable: str = 'datalim') -> None:
        """Only 'equal' (one metre is as long on both axes), by widening the data limits."""
        if aspect != 'equal' or adjustable != 'datalim':
            raise PlotError(f'aspect {aspect!r}/{adjustable!r}: only "equal" with "datalim"')
        self.equal = True

    def axis(self, state: str) -> None:
        """``axis('off')`` hides the panel."""
        self.visible = state != 'off'

    def to_px(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (column, row; floats) of data (x, y) after ``Figure.render``."""
        left, top, w, h = self.box
        (x0, x1), (y0, y1) = self.xlim, self.ylim
        return (left + (np.asarray(x, float) - x0) * (w / (x1 - x0)),
                top + h - (np.asarray(y, float) - y0) * (h / (y1 - y0)))

    def limits(self) -> None:
        """Data limits: the data's range plus 5 % each side; 'equal' widens one axis."""
        xs = [v for ln in self.lines for v in (np.nanmin(ln.x), np.nanmax(ln.x)) if ln.x.size]
        ys = [v for ln in self.lines for v in (np.nanmin(ln.y), np.nanmax(ln.y)) if ln.y.size]
        xs += [v for s in self.spans for v in (s.x0, s.x1)]
        ys += [h[0] for h in self.hlines]
        xs, ys = [v for v in xs if np.isfinite(v)], [v for v in ys if np.isfinite(v)]
        lo_x, hi_x = (min(xs), max(xs)) if xs else (0.0, 1.0)
        lo_y, hi_y = (min(ys), max(ys)) if ys else (0.0, 1.0)
        (lo_x, hi_x), (lo_y, hi_y) = _widen(lo_x, hi_x), _widen(lo_y, hi_y)
        if self.equal:
            _, _, w, h = self.box
            scale = min(w / (hi_x - lo_x), h / (hi_y - lo_y))
            cx, cy = (lo_x + hi_x) / 2, (lo_y + hi_y) / 2
            lo_x, hi_x = cx - w / scale / 2, cx + w / scale / 2
            lo_y, hi_y = cy - h / scale / 2, cy + h / scale / 2
        self.xlim, self.ylim = (lo_x, hi_x), (lo_y, hi_y)


def _steps(length_px: int, per_tick_px: int) -> int:
    """Most tick steps on an axis ``length_px`` long: one per two (y) or three (x) label
    heights, 3 to 9, as matplotlib's automatic locator chooses."""
    return min(9, max(3, int(length_px / per_tick_px)))


def _widen(lo: float, hi: float) -> tuple[float, float]:
    if hi - lo <= 1e-12 * max(1.0, abs(lo)):
        pad = max(abs(lo) * 0.05, 0.05)
        return lo - pad, hi + pad
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


class Figure:
    """A grid of panels under a title, rendered to an RGB image and saved as PNG."""

    def __init__(self, rows: int = 2, cols: int = 2, figsize: tuple[float, float] = (12, 9),
                 dpi: float = 110, title: str = '') -> None:
        self.rows, self.cols, self.dpi, self.title = rows, cols, dpi, title
        self.size = (round(figsize[0] * dpi), round(figsize[1] * dpi))
        self.panels = [Panel() for _ in range(rows * cols)]

    def px(self, points: float) -> int:
        """Points to pixels at this figure's dpi."""
        return max(1, round(points * self.dpi / 72))

    def thickness(self, lw: float) -> int:
        """cv2 thickness of a line ``lw`` points wide: an antialiased 1 is ~1.5 px, as wide
        as matplotlib's lw 1 at 110 dpi."""
        return max(1, round(lw * self.dpi / 72 - 0.5))

    def render(self) -> np.ndarray:
        """The figure as an (H, W, 3) uint8 RGB array."""
        width, height = self.size
        img = np.full((height, width, 3), 255, np.uint8)
        texts: list[tuple] = []
        top_band = self.px(24) if self.title else self.px(4)
        if self.title:
            texts.append((width / 2, self.px(12), self.title, self.px(12), 'mm', 0))
        cell_w, cell_h = width / self.cols, (height - top_band) / self.rows
        for k, panel in enumerate(self.panels):
            if not panel.visible:
                continue
            r, c = divmod(k, self.cols)
            self._draw_panel(img, texts, panel, c * cell_w, top_band + r * cell_h, cell_w, cell_h)
        pil = Image.fromarray(img)
        draw = ImageDraw.Draw(pil)
        for x, y, text, size, anchor, angle in texts:
            _text(pil, draw, x, y, text, font(size), anchor, angle)
        return np.asarray(pil)

    def save(self, path: Path) -> Path:
        """Render and write ``path`` (PNG: zlib level 3 with libpng's "up" row filter, half
        the CPU of its adaptive filter choice for a smaller file on these mostly white
        images: 19 against 37 ms for 1320 x 990)."""
        ok, png = cv2.imencode('.png', np.ascontiguousarray(self.render()[:, :, ::-1]),
                               [cv2.IMWRITE_PNG_COMPRESSION, 3,
                                cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_UP])
        if not ok:
            raise PlotError(f'{path}: OpenCV could not encode the figure as PNG')
        Path(path).write_bytes(png.tobytes())
        return Path(path)

    def _draw_panel(self, img, texts, panel: Panel, x0: float, y0: float, w: float, h: float) -> None:
        tick_px, label_px = self.px(10), self.px(10)
        title_px = self.px(panel.title_pt)
        title_lines = panel.title.count('\n') + 1 if panel.title else 0
        pad = self.px(6)
        top = y0 + pad + title_lines * round(title_px * 1.2) + (pad if panel.title else 0)
        bottom = y0 + h - pad - (round(label_px * 1.3) if panel.xlabel else 0) - round(tick_px * 1.4)
        provisional_left = x0 + pad + self.px(48)
        right = x0 + w - self.px(14)
        panel.box = (round(provisional_left), round(top), round(right - provisional_left),
                     round(bottom - top))
        panel.limits()
        yt, yd = nice_ticks(*panel.ylim, _steps(panel.box[3], self.px(20)))
        ylabels = [tick_label(v, yd) for v in yt]
        tick_font = font(tick_px)
        widest = max((tick_font.getlength(s) for s in ylabels), default=0.0)
        left = x0 + pad + (round(label_px * 1.3) if panel.ylabel else 0) + widest + self.px(7)
        panel.box = (round(left), round(top), round(right - left), round(bottom - top))
        panel.limits()  # again: the equal aspect depends on the box
        xt, xd = nice_ticks(*panel.xlim, _steps(panel.box[2], self.px(30)))
        yt, yd = nice_ticks(*panel.ylim, _steps(panel.box[3], self.px(20)))
        bl, bt, bw, bh = panel.box
        area = img[bt:bt + bh, bl:bl + bw]
        _spans(area, panel)
        gx, _ = panel.to_px(xt, 0.0)
        _, gy = panel.to_px(0.0, yt)
        for x in gx:
            cv2.line(img, (round(x), bt), (round(x), bt + bh - 1), GRID_RGB, 1)
        for y in gy:
            cv2.line(img, (bl, round(y)), (bl + bw - 1, round(y)), GRID_RGB, 1)
        clip = img[bt:bt + bh, bl:bl + bw]  # lines are drawn into the axes box only
        for y, colour, lw in panel.hlines:
            _, py = panel.to_px(0.0, y)
            cv2.line(clip, (0, round(py - bt)), (bw - 1, round(py - bt)), colour,
                     self.thickness(lw), cv2.LINE_AA)
        before = clip.copy()
        for line in panel.lines:
            self._draw_line(clip, panel, line)
        ink = np.any(clip != before, axis=2)  # the pixels the lines drew
        cv2.rectangle(img, (bl - 1, bt - 1), (bl + bw, bt + bh), (0, 0, 0), 1)
        tl = self.px(3.5)
        for x, v in zip(gx, xt):
            cv2.line(img, (round(x), bt + bh), (round(x), bt + bh + tl), (0, 0, 0), 1)
            texts.append((x, bt + bh + tl + 2, tick_label(v, xd), tick_px, 'mt', 0))
        for y, v in zip(gy, yt):
            cv2.line(img, (bl - tl, round(y)), (bl - 1, round(y)), (0, 0, 0), 1)
            texts.append((bl - tl - 3, y, tick_label(v, yd), tick_px, 'rm', 0))
        if panel.title:
            texts.append((bl + bw / 2, bt - pad, panel.title, title_px, 'md', 0))
        if panel.xlabel:
            texts.append((bl + bw / 2, bt + bh + tl + round(tick_px * 1.3), panel.xlabel,
                          label_px, 'mt', 0))
        if panel.ylabel:
            texts.append((x0 + pad, bt + bh / 2, panel.ylabel, label_px, 'lm', 90))
        self._legend(img, texts, panel, ink)

    def _draw_line(self, clip, panel: Panel, line: _Line) -> None:
        """Draw one line into the axes box image."""
        bl, bt, _, _ = panel.box
        px, py = panel.to_px(line.x, line.y)
        px, py = px - bl, py - bt
        finite = np.isfinite(px) & np.isfinite(py)
        edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
        thick = self.thickness(line.lw)
        pieces = []
        for a, b in zip(edges[::2], edges[1::2]):
            pts = decimate(px[a:b], py[a:b])
            if line.ls != '-':
                on, off = DASHES[line.ls]
                scale = max(1.0, line.lw * self.dpi / 72)
                pieces += dash_runs(pts, on * scale, off * scale)
            else:
                pieces.append(fixed_point(pts))
        if pieces:
            cv2.polylines(clip, pieces, False, line.colour, thick, cv2.LINE_AA, shift=4)

    def _legend(self, img, texts, panel: Panel, ink: np.ndarray) -> None:
        """Legend of the labelled lines and spans, in the candidate spot covering the fewest
        pixels of the lines (``ink``, a mask of the axes box; 'best'), or at the centre."""
        entries = [(ln.label, ln.colour, ln.lw, ln.ls, None) for ln in panel.lines if ln.label]
        seen = set()
        for s in panel.spans:
            if s.label and s.label not in seen:
                seen.add(s.label)
                entries.append((s.label, s.colour, 0.0, '-', s.alpha))
        if not entries:
            return
        size = self.px(7)
        f = font(size)
        row = round(size * 1.45)
        sample = self.px(18)
        box_w = round(sample + self.px(8) + max(f.getlength(e[0]) for e in entries) + self.px(6))
        box_h = row * len(entries) + self.px(6)
        bl, bt, bw, bh = panel.box
        m = self.px(4)
        xs = {'l': bl + m, 'c': bl + (bw - box_w) // 2, 'r': bl + bw - box_w - m}
        ys = {'u': bt + m, 'c': bt + (bh - box_h) // 2, 'l': bt + bh - box_h - m}
        spots = [(xs[a], ys[b]) for b, a in (('u', 'r'), ('u', 'l'), ('l', 'l'), ('l', 'r'),
                                              ('c', 'r'), ('c', 'l'), ('l', 'c'), ('u', 'c'),
                                              ('c', 'c'))]
        if panel.legend_loc == 'center':
            spots = spots[-1:]
        def inside(spot):
            x, y = spot[0] - bl, spot[1] - bt
            return int(np.count_nonzero(ink[max(0, y):y + box_h, max(0, x):x + box_w]))
        x, y = min(spots, key=inside)  # first of the emptiest, in matplotlib's order
        region = img[y:y + box_h, x:x + box_w]
        region[:] = (region * 0.2 + 255 * 0.8).astype(np.uint8)
        cv2.rectangle(img, (x, y), (x + box_w - 1, y + box_h - 1), (204, 204, 204), 1)
        for i, (label, colour, lw, ls, alpha) in enumerate(entries):
            cy = y + self.px(3) + row * i + row // 2
            sx = x + self.px(4)
            if alpha is not None:
                patch = img[cy - row // 3:cy + row // 3, sx:sx + sample]
                patch[:] = (patch * (1 - alpha) + np.array(colour) * alpha).astype(np.uint8)
            else:
                pts_s = np.array([[sx, cy], [sx + sample, cy]], float)
                pieces = [fixed_point(pts_s)] if ls == '-' else dash_runs(
                    pts_s, *(d * max(1.0, lw * self.dpi / 72) for d in DASHES[ls]))
                cv2.polylines(img, pieces, False, colour, self.thickness(lw), cv2.LINE_AA,
                              shift=4)
            texts.append((sx + sample + self.px(5), cy, label, size, 'lm', 0))


def _spans(area: np.ndarray, panel: Panel) -> None:
    """Blend the panel's spans into its axes box, one pass per colour and alpha."""
    bl = panel.box[0]
    groups: dict[tuple, np.ndarray] = {}
    for s in panel.spans:
        a, b = panel.to_px(np.array([s.x0, s.x1]), 0.0)[0] - bl
        a, b = max(0, int(math.floor(a))), min(area.shape[1], max(int(math.floor(a)) + 1,
                                                                  int(math.ceil(b))))
        mask = groups.setdefault((s.colour, s.alpha), np.zeros(area.shape[1], bool))
        mask[a:b] = True
    for (colour, alpha), mask in groups.items():
        cols = area[:, mask].astype(np.float32)
        area[:, mask] = (cols * (1 - alpha) + np.array(colour, np.float32) * alpha).astype(np.uint8)


def _text(pil: Image.Image, draw: ImageDraw.ImageDraw, x: float, y: float, text: str,
          f: ImageFont.FreeTypeFont, anchor: str, angle: int) -> None:
    """Black text at (x, y) with a Pillow anchor; ``angle`` 90 turns it to read upwards
    (then ``anchor`` 'lm' puts its top edge at x, centred on y)."""
    if angle == 0:
        lines = text.split('\n')
        step = round(f.size * 1.2)
        for i, line in enumerate(lines):  # several lines stack upwards from a bottom anchor
            shift = (i - (len(lines) - 1)) * step if anchor[1] == 'd' else i * step
            draw.text((x, y + shift), line, font=f, fill=(0, 0, 0), anchor=anchor)
        return
    left, top, right, bottom = f.getbbox(text)
    tile = Image.new('L', (right - left + 2, bottom - top + 2), 0)
    ImageDraw.Draw(tile).text((1 - left, 1 - top), text, font=f, fill=255)
    tile = tile.rotate(90, expand=True)
    pil.paste((0, 0, 0), (round(x), round(y - tile.height / 2)), tile)
