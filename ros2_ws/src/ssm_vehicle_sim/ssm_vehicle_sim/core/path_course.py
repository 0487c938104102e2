"""A taped course of straight lines and circular arcs, as a course file describes it.

``PathCourse`` answers the same questions as the oval ``Course`` (signed distance to the
centreline, progress of the nearest centreline point, pose and curvature at a progress,
segment kind, tape gaps) for any chain of pieces: the segments of a course file (``line``,
``arc``) or the straight pieces between the rows of a sampled polyline. Pieces join end to
start; a closed course's last piece ends where the first begins, an open one (a forklift's
path to a bay) has two ends.

Distances are exact (nearest point on each piece, then the nearest piece), vectorised over
points and pieces with numpy: a chain has at most a few thousand pieces, so a (pieces x
points) array is small. Signed distance is positive to the right of the driving direction
(outside of a counter-clockwise loop, as on the oval). Hand-written because the queries are
a few lines of planar geometry per piece kind; shapely gives unsigned distances and
``project`` on lines only (no arcs, no sign), and would be a dependency of every node.

Segment kinds for the metrics: a ``line`` is a straight, an ``arc`` a curve; a polyline
piece is a curve when the turn at either of its ends exceeds ``STRAIGHT_CURVATURE``, and
neighbouring pieces of one kind form one segment.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ssm_vehicle_sim.core.course import Segment, SegmentKind, in_gaps
from ssm_vehicle_sim.core.errors import CourseError

STRAIGHT_CURVATURE = 0.2
"""Largest |curvature| [1/m] of a polyline piece that still counts as straight (R > 5 m)."""

TWO_PI = 2.0 * math.pi
SCALAR_PIECES = 64
"""Courses with at most this many pieces answer a scalar ``progress`` in plain floats."""


@dataclass(frozen=True)
class Piece:
    """One piece of the chain.

    Attributes:
        kind: ``line`` or ``arc``.
        x0, y0, heading0: start point [m] and driving direction there [rad].
        length: arc length [m] (> 0).
        curvature: signed curvature [1/m]: 0 for a line, +1/R turning left, -1/R right.
        label: how error messages name it (``segment 3``, ``row 17``).
        kind_hint: segment kind for the metrics (``straight`` or ``curve``).
        nominal_curvature: curvature [1/m] of the curve the piece stands for: ``curvature``
            for a file segment, the turn at its vertices for a straight polyline piece.
    """

    kind: str
    x0: float
    y0: float
    heading0: float
    length: float
    curvature: float
    label: str
    kind_hint: SegmentKind
    nominal_curvature: float = 0.0

    def pose_at(self, t: float) -> tuple[float, float, float]:
        """Point [m] and heading [rad] at distance ``t`` [m] along the piece."""
        h, k = self.heading0, self.curvature
        if k == 0.0:
            return self.x0 + t * math.cos(h), self.y0 + t * math.sin(h), h
        r = 1.0 / k
        a = h + k * t
        return self.x0 + r * (math.sin(a) - math.sin(h)), self.y0 - r * (math.cos(a) - math.cos(h)), a

    @property
    def end(self) -> tuple[float, float, float]:
        """End point [m] and heading [rad]."""
        return self.pose_at(self.length)


@dataclass(frozen=True)
class PathCourse:
    """A chain of pieces with a tape along it.

    Attributes:
        pieces: the chain, in driving order.
        tape_width: width of the white tape [m].
        closed: True for a loop (progress wraps at ``lap_length``), False for a path.
        gaps: progress intervals ``(s_start, s_end)`` [m] where the tape is covered.
        name: where the course came from (file path), for messages and figures.
    """

    pieces: tuple[Piece, ...]
    tape_width: float
    closed: bool
    gaps: tuple[tuple[float, float], ...] = field(default=())
    name: str = ''

    def __post_init__(self) -> None:
        if not self.pieces:
            raise CourseError(f'{self.name}: a course needs at least one segment')
        if not self.tape_width > 0.0:
            raise CourseError(f'{self.name}: tape_width must be > 0 [m], got {self.tape_width}')
        s0 = np.concatenate([[0.0], np.cumsum([p.length for p in self.pieces])])
        object.__setattr__(self, '_s0', s0)
        for a, b in self.gaps:
            if not (0.0 <= a < b <= self.lap_length):
                raise CourseError(f'tape gap ({a}, {b}) must satisfy 0 <= start < end <= course '
                                  f'length {self.lap_length:.4f} m')
        lines = [(i, p) for i, p in enumerate(self.pieces) if p.curvature == 0.0]
        arcs = [(i, p) for i, p in enumerate(self.pieces) if p.curvature != 0.0]
        object.__setattr__(self, '_lines', _line_table(lines, s0))
        object.__setattr__(self, '_arcs', _arc_table(arcs, s0))
        object.__setattr__(self, '_segments', _segment_table(self.pieces, s0))
        rows, n_line, n_arc = [], 0, 0
        for p in self.pieces:
            rows.append(('line', n_line) if p.curvature == 0.0 else ('arc', n_arc))
            n_line, n_arc = (n_line + 1, n_arc) if p.curvature == 0.0 else (n_line, n_arc + 1)
        object.__setattr__(self, '_rows', tuple(rows))
        scalar = []
        for i, p in enumerate(self.pieces):
            key = (float(s0[i]), i)
            if p.curvature == 0.0:
                scalar.append((True, key, p.x0, p.y0, math.cos(p.heading0), math.sin(p.heading0),
                               p.length, 0.0, 0.0, 0.0))
            else:
                r, sg = 1.0 / abs(p.curvature), (1.0 if p.curvature > 0 else -1.0)
                cx = p.x0 - sg * r * math.sin(p.heading0)
                cy = p.y0 + sg * r * math.cos(p.heading0)
                ex, ey, _ = p.end
                scalar.append((False, key, cx, cy, r, sg, math.atan2(p.y0 - cy, p.x0 - cx),
                               p.length / r, ex, ey))
        object.__setattr__(self, '_scalar', tuple(scalar))
        object.__setattr__(self, '_starts', tuple((p.x0, p.y0) for p in self.pieces))

    # --- derived geometry -------------------------------------------------------------
    @property
    def lap_length(self) -> float:
        """Length of the centreline [m] (one lap of a closed course)."""
        return float(self._s0[-1])

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """Where the course begins: x, y [m], heading [rad]."""
        p = self.pieces[0]
        return p.x0, p.y0, p.heading0

    @property
    def end_pose(self) -> tuple[float, float, float]:
        """Where the centreline ends: x, y [m], heading [rad]."""
        return self.pieces[-1].end

    def segment_table(self) -> tuple[Segment, ...]:
        """The segments (kind, index among its kind, progress interval) in driving order."""
        return self._segments

    def max_curvature(self) -> tuple[float, str]:
        """Largest |curvature| [1/m] of the centreline and the piece that has it (its label)."""
        best = max(self.pieces, key=lambda p: abs(p.nominal_curvature))
        return abs(best.nominal_curvature), best.label

    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box of the centreline: x_min, y_min, x_max, y_max [m]."""
        pts = self.centreline(max(64, int(self.lap_length / 0.005)))
        return (float(pts[:, 0].min()), float(pts[:, 1].min()),
                float(pts[:, 0].max()), float(pts[:, 1].max()))

    # --- queries ----------------------------------------------------------------------
    def nearest(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest centreline point of each (x, y) [m]: signed distance [m] (> 0 right of the
        driving direction), its progress [m] in [0, lap_length], and the index of its piece.
        Ties (a joint) go to the earlier piece."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        y = np.atleast_1d(np.asarray(y, dtype=float))
        parts = [t for t in (_lines_nearest(self._lines, x, y), _arcs_nearest(self._arcs, x, y))
                 if t is not None]
        if len(parts) == 1:  # one kind of piece (a polyline): already in piece order
            dist, sd, s, idx = parts[0]
            k = np.argmin(dist, axis=0)
            cols = np.arange(x.size)
            return sd[k, cols], s[k, cols], idx[k]
        dist = np.concatenate([p[0] for p in parts])   # unsigned, (pieces, N)
        sd = np.concatenate([p[1] for p in parts])
        s = np.concatenate([p[2] for p in parts])
        idx = np.concatenate([p[3] for p in parts])
        order = np.argsort(idx, kind='stable')          # piece order, so ties go to the earlier
        dist, sd, s, idx = dist[order], sd[order], s[order], idx[order]
        k = np.argmin(dist, axis=0)
        cols = np.arange(x.size)
        return sd[k, cols], s[k, cols], idx[k]

    def piece_nearest(self, i: int, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unsigned distance [m] from points (x, y) [m] (1-d arrays) to piece ``i`` alone, and
        the progress [m] of its nearest point there (for building per-piece distance fields)."""
        kind, row = self._rows[i]
        tab = self._lines if kind == 'line' else self._arcs
        sub = {k: v[row:row + 1] for k, v in tab.items()}
        near = _lines_nearest(sub, x, y) if kind == 'line' else _arcs_nearest(sub, x, y)
        return near[0][0], near[2][0]

    def signed_distance(self, x, y):
        """Distance from (x, y) [m] to the centreline [m]; positive right of the driving
        direction (outside a counter-clockwise loop). Beyond an open end: to the end point."""
        return self._shaped(x, y, 0)

    def progress(self, x, y):
        """Progress [m] of the centreline point nearest to (x, y): in [0, lap_length) on a
        closed course, [0, lap_length] on an open one.

        Two finite Python floats on a course of at most ``SCALAR_PIECES`` pieces take a
        plain-float path (the plant's lap counter calls this every step), equal to the array
        path to rounding (math's and numpy's hypot and atan2 may differ in the last bit).
        """
        if (type(x) is float and type(y) is float and len(self.pieces) <= SCALAR_PIECES
                and math.isfinite(x) and math.isfinite(y)):
            s = self._progress_scalar(x, y)
            return s % self.lap_length if self.closed else s
        return self._shaped(x, y, 1)

    def _shaped(self, x, y, which: int):
        """Item ``which`` of :meth:`nearest` (0 distance, 1 progress) in the shape of x, y."""
        bx, by = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        v = self.nearest(bx.ravel(), by.ravel())[which]
        if which == 1 and self.closed:
            v = np.mod(v, self.lap_length)
        return float(v[0]) if bx.ndim == 0 else v.reshape(bx.shape)

    def _progress_scalar(self, x: float, y: float) -> float:
        """Progress [m] of the nearest centreline point of one point, piece by piece."""
        best, best_s = math.inf, 0.0
        for line, s0, a, b, c, d, e, f, g, h in self._scalar:
            if line:  # a, b start; c, d direction; e length
                dx, dy = x - a, y - b
                t = dx * c + dy * d
                t = 0.0 if t < 0.0 else (e if t > e else t)
                dist = math.hypot(dx - t * c, dy - t * d)
            else:  # a, b centre; c radius; d sign; e start angle; f sweep; g, h end point
                tau = (d * (math.atan2(y - b, x - a) - e)) % TWO_PI
                if tau <= f:
                    dist, t = abs(math.hypot(x - a, y - b) - c), tau * c
                else:
                    x0, y0 = self._starts[int(s0[1])]
                    d_start, d_end = math.hypot(x - x0, y - y0), math.hypot(x - g, y - h)
                    dist, t = (d_start, 0.0) if d_start <= d_end else (d_end, f * c)
            if dist < best:
                best, best_s = dist, s0[0] + t
        return best_s

    def _wrap(self, s: float) -> float:
        return float(s) % self.lap_length if self.closed else min(max(float(s), 0.0), self.lap_length)

    def _piece_at(self, s: float) -> tuple[int, float]:
        s = self._wrap(s)
        i = int(np.searchsorted(self._s0, s, side='right')) - 1
        i = min(max(i, 0), len(self.pieces) - 1)
        return i, s - float(self._s0[i])

    def pose_at(self, s: float) -> tuple[float, float, float]:
        """Centreline point (x [m], y [m]) and driving direction [rad] at progress ``s`` [m]."""
        i, t = self._piece_at(s)
        return self.pieces[i].pose_at(t)

    def curvature_at(self, s: float) -> float:
        """Signed curvature [1/m] at progress ``s`` (> 0 turning left; a polyline piece
        gives the turn of the curve it samples)."""
        return self.pieces[self._piece_at(s)[0]].nominal_curvature

    def segment_at(self, s: float) -> tuple[SegmentKind, int]:
        """Kind and index (among segments of its kind) of the segment at progress ``s``."""
        s = self._wrap(s)
        for seg in self._segments:
            if s < seg.end:
                return seg.kind, seg.index
        last = self._segments[-1]
        return last.kind, last.index

    def in_gap(self, s):
        """True where progress ``s`` [m] lies in a covered stretch of tape."""
        return in_gaps(self.gaps, s)

    def centreline(self, n: int = 720) -> np.ndarray:
        """``n`` points (x, y) [m] evenly spaced along the centreline, for drawing (an open
        course's last point is its end)."""
        ss = np.linspace(0.0, self.lap_length, n, endpoint=not self.closed)
        return np.array([self.pose_at(s)[:2] for s in ss])


# --- per-kind tables and nearest points ----------------------------------------------------
def _line_table(lines, s0):
    if not lines:
        return None
    idx = np.array([i for i, _ in lines])
    p = [q for _, q in lines]
    col = lambda v: np.array(v, dtype=float)[:, None]  # noqa: E731 - (pieces, 1) columns
    return {'idx': idx, 'x0': col([q.x0 for q in p]), 'y0': col([q.y0 for q in p]),
            'ux': col([math.cos(q.heading0) for q in p]), 'uy': col([math.sin(q.heading0) for q in p]),
            'len': col([q.length for q in p]), 's0': col([s0[i] for i in idx])}


def _arc_table(arcs, s0):
    if not arcs:
        return None
    idx = np.array([i for i, _ in arcs])
    p = [q for _, q in arcs]
    col = lambda v: np.array(v, dtype=float)[:, None]  # noqa: E731
    r = [1.0 / abs(q.curvature) for q in p]
    sign = [1.0 if q.curvature > 0 else -1.0 for q in p]   # +1: centre on the left
    cx = [q.x0 - sg * ri * math.sin(q.heading0) for q, sg, ri in zip(p, sign, r)]
    cy = [q.y0 + sg * ri * math.cos(q.heading0) for q, sg, ri in zip(p, sign, r)]
    start_angle = [math.atan2(q.y0 - y, q.x0 - x) for q, x, y in zip(p, cx, cy)]
    ends = [q.end for q in p]
    return {'idx': idx, 'cx': col(cx), 'cy': col(cy), 'r': col(r), 'sign': col(sign),
            'a0': col(start_angle), 'sweep': col([q.length * abs(q.curvature) for q in p]),
            'len': col([q.length for q in p]), 's0': col([s0[i] for i in idx]),
            'x0': col([q.x0 for q in p]), 'y0': col([q.y0 for q in p]),
            'x1': col([e[0] for e in ends]), 'y1': col([e[1] for e in ends]),
            'h0': col([q.heading0 for q in p]), 'h1': col([e[2] for e in ends])}


def _side(hx, hy, dx, dy):
    """+1 where (dx, dy) lies right of direction (hx, hy), else -1 (0 counts as right)."""
    return np.where(hx * dy - hy * dx > 0.0, -1.0, 1.0)


def _lines_nearest(tab, x, y):
    if tab is None:
        return None
    dx, dy = x[None, :] - tab['x0'], y[None, :] - tab['y0']
    t = np.clip(dx * tab['ux'] + dy * tab['uy'], 0.0, tab['len'])
    ex, ey = dx - t * tab['ux'], dy - t * tab['uy']
    dist = np.hypot(ex, ey)
    sd = dist * _side(tab['ux'], tab['uy'], dx, dy)
    return dist, sd, tab['s0'] + t, tab['idx']


def _arcs_nearest(tab, x, y):
    if tab is None:
        return None
    rx, ry = x[None, :] - tab['cx'], y[None, :] - tab['cy']
    rho = np.hypot(rx, ry)
    tau = np.mod(tab['sign'] * (np.arctan2(ry, rx) - tab['a0']), TWO_PI)  # swept angle
    on = tau <= tab['sweep']
    d_arc = np.abs(rho - tab['r'])
    sd_arc = tab['sign'] * (rho - tab['r'])
    d_start = np.hypot(x[None, :] - tab['x0'], y[None, :] - tab['y0'])
    d_end = np.hypot(x[None, :] - tab['x1'], y[None, :] - tab['y1'])
    use_start = d_start <= d_end
    d_cap = np.where(use_start, d_start, d_end)
    side_start = _side(np.cos(tab['h0']), np.sin(tab['h0']), x[None, :] - tab['x0'], y[None, :] - tab['y0'])
    side_end = _side(np.cos(tab['h1']), np.sin(tab['h1']), x[None, :] - tab['x1'], y[None, :] - tab['y1'])
    dist = np.where(on, d_arc, d_cap)
    sd = np.where(on, sd_arc, d_cap * np.where(use_start, side_start, side_end))
    s = tab['s0'] + np.where(on, tau * tab['r'], np.where(use_start, 0.0, tab['len']))
    return dist, sd, s, tab['idx']


def _segment_table(pieces, s0) -> tuple[Segment, ...]:
    """Neighbouring polyline pieces of one kind merge; file segments stay one each."""
    out: list[Segment] = []
    count = {'straight': 0, 'curve': 0}
    for i, p in enumerate(pieces):
        kind = p.kind_hint
        merge = out and out[-1].kind == kind and p.label.startswith('row') and \
            pieces[i - 1].label.startswith('row')
        if merge:
            out[-1] = Segment(kind, out[-1].index, out[-1].start, float(s0[i + 1]))
        else:
            out.append(Segment(kind, count[kind], float(s0[i]), float(s0[i + 1])))
            count[kind] += 1
    return tuple(out)
