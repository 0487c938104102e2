"""Course files: a taped layout as YAML segments from a start pose, or a sampled polyline.

Segments (format in docs/COURSES.md): ``start: {x, y, heading}`` [m, m, rad], ``tape_width``
[m], ``closed``, ``segments`` of ``line: L`` [m] and ``arc: {radius: R, angle: DEG}`` (positive
turns left), ``gaps`` as progress pairs [m]. Polyline: ``polyline: FILE.csv`` instead of
``start`` and ``segments``, one ``x,y`` [m] per row (optional header, ``#`` comments), relative
to the YAML file; a closed polyline may repeat its first point as its last.

Refused, with one line naming the file, its line and the segment or row: unknown keys, bad
numbers, a closed course whose last segment does not end at the start pose (within
``JOIN_TOLERANCE`` m and ``JOIN_HEADING_TOLERANCE`` rad), a polyline row that repeats the
previous point, and a centreline that crosses or touches itself (progress would be
ambiguous there).

A segment file that describes the paper's oval exactly (start heading 0, ``line L``, ``arc R
180``, ``line L``, ``arc R 180``, closed) builds the closed-form ``Course``, so it gives the
built-in oval's runs bit for bit and its renderer fast path.

Bundled courses (``ssm_vehicle_sim/courses/``) are named without a suffix (``s_bend``).
"""
from __future__ import annotations

import csv
import functools
import math
from pathlib import Path
from typing import Any

import numpy as np

from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.errors import CourseError
from ssm_vehicle_sim.core.path_course import STRAIGHT_CURVATURE, PathCourse, Piece

JOIN_TOLERANCE = 1e-3
"""Largest distance [m] between a closed course's end and its start."""
JOIN_HEADING_TOLERANCE = math.radians(0.1)
"""Largest heading difference [rad] between a closed course's end and its start."""
REPEAT_TOLERANCE = 1e-6
"""Polyline rows closer than this [m] repeat a point."""
CROSSING_SAMPLE = 0.01
"""Arc sampling [m] for the self-crossing check of segment files."""
CROSSING_CLEARANCE = 1e-3
"""Parts of the centreline closer than this [m] touch (a crossing is closer still)."""
CROSSING_SKIP = 0.05
"""Parts closer than this [m] along the path are neighbours, not a crossing."""
BUNDLED_DIR = Path(__file__).resolve().parent.parent / 'courses'
TOP_KEYS = ('description', 'start', 'tape_width', 'closed', 'segments', 'polyline', 'gaps')


def bundled() -> list[str]:
    """Names of the bundled course files."""
    return sorted(p.stem for p in BUNDLED_DIR.glob('*.yaml'))


def resolve(text: str) -> Path:
    """Path of a course file given as a bundled name (no suffix, no folder) or a path."""
    if '/' not in text and not text.endswith(('.yaml', '.yml')):
        path = BUNDLED_DIR / f'{text}.yaml'
        if not path.is_file():
            raise CourseError(f'course.file: unknown bundled course {text!r}; choose one of '
                              f'{", ".join(bundled())} or give a path to a .yaml file')
        return path
    path = Path(text).expanduser().resolve()
    if not path.is_file():
        raise CourseError(f'course.file: {text} does not exist (bundled courses: '
                          f'{", ".join(bundled())})')
    return path


def load(text: str) -> Course | PathCourse:
    """The course of a course file (cached per file version). Raises CourseError."""
    path = resolve(text)
    st = path.stat()
    return _load_cached(str(path), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=16)
def _load_cached(path: str, _mtime_ns: int, _size: int) -> Course | PathCourse:
    import yaml  # PyYAML; only needed for course files
    p = Path(path)
    try:
        root = yaml.compose(p.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise CourseError(f'{p}: cannot read the course file: {exc}') from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        raise CourseError(f'{p}{":" + str(mark.line + 1) if mark else ""}: malformed YAML: '
                          f'{getattr(exc, "problem", exc)}') from None
    if not isinstance(root, yaml.MappingNode):
        raise CourseError(f'{p}:1: a course file is a mapping with tape_width, closed and '
                          f'segments (or polyline)')
    nodes = {str(k.value): v for k, v in root.value}
    lines = {str(k.value): k.start_mark.line + 1 for k, _ in root.value}
    for key in nodes:
        if key not in TOP_KEYS:
            raise CourseError(f'{p}:{lines[key]}: unknown key {key!r}; a course file has '
                              f'{", ".join(TOP_KEYS)}')
    data = {k: yaml.safe_load(yaml.serialize(v)) for k, v in nodes.items()}
    where = lambda key: f'{p}:{lines.get(key, 1)}'  # noqa: E731
    tape = _number(data.get('tape_width'), where('tape_width'), 'tape_width', low=1e-4)
    closed = data.get('closed')
    if not isinstance(closed, bool):
        raise CourseError(f'{where("closed")}: closed must be true (a loop) or false (an open '
                          f'path), got {closed!r}')
    gaps = _gaps(data.get('gaps', []), where('gaps'))
    if ('segments' in data) == ('polyline' in data):
        raise CourseError(f'{p}:1: give either segments (with start) or polyline: FILE.csv')
    if 'segments' in data:
        if 'start' not in data:
            raise CourseError(f'{p}:1: segments need start: {{x: X, y: Y, heading: RAD}}')
        pieces, oval = _segments(data, nodes['segments'], p, where)
        if oval is not None and closed:
            return Course(oval[0], oval[1], oval[2], oval[3], tape, gaps)
    else:
        if 'start' in data:
            raise CourseError(f'{where("start")}: a polyline starts at its first row; remove start')
        pieces = _polyline(data['polyline'], closed, p, where('polyline'))
    if closed and 'segments' in data:
        _check_join(pieces, p, where)
    _check_crossings(pieces, closed, p)
    try:
        return PathCourse(tuple(pieces), tape, closed, gaps, name=str(p))
    except CourseError as exc:
        raise CourseError(f'{where("gaps")}: {exc}') from None


def _number(value: Any, where: str, name: str, low: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CourseError(f'{where}: {name} must be a finite number, got {value!r}')
    if low is not None and value < low:
        raise CourseError(f'{where}: {name} must be >= {low:g}, got {value!r}')
    return float(value)


def _gaps(value: Any, where: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list) or len(value) % 2:
        raise CourseError(f'{where}: gaps must be a list of progress pairs [s0_start, s0_end, ...] '
                          f'[m], got {value!r}')
    g = [_number(v, where, 'gaps') for v in value]
    return tuple((g[i], g[i + 1]) for i in range(0, len(g), 2))


def _segments(data, seq_node, p: Path, where):
    import yaml
    start = data['start']
    if not isinstance(start, dict) or set(start) != {'x', 'y', 'heading'}:
        raise CourseError(f'{where("start")}: start must be {{x: X, y: Y, heading: RAD}} [m, m, rad], '
                          f'got {start!r}')
    x, y, h = (_number(start[k], where('start'), f'start.{k}') for k in ('x', 'y', 'heading'))
    segs = data['segments']
    if not isinstance(segs, list) or not segs or not isinstance(seq_node, yaml.SequenceNode):
        raise CourseError(f'{where("segments")}: segments must be a non-empty list of '
                          f'`line: L` and `arc: {{radius: R, angle: DEG}}`')
    pieces, raw = [], []
    for i, (seg, node) in enumerate(zip(segs, seq_node.value), start=1):
        at = f'{p}:{node.start_mark.line + 1}: segment {i}'
        if isinstance(seg, dict) and set(seg) == {'line'}:
            length = _number(seg['line'], at, 'line', low=0.0)
            if length <= 0.0:
                raise CourseError(f'{at}: line must be longer than 0 m, got {length}')
            piece = Piece('line', x, y, h, length, 0.0, f'segment {i} (line)', 'straight', 0.0)
            raw.append(('line', length, 0.0))
        elif isinstance(seg, dict) and set(seg) == {'arc'} and isinstance(seg['arc'], dict) \
                and set(seg['arc']) == {'radius', 'angle'}:
            r = _number(seg['arc']['radius'], at, 'arc radius', low=0.0)
            deg = _number(seg['arc']['angle'], at, 'arc angle')
            if r <= 0.0 or deg == 0.0 or abs(deg) > 360.0:
                raise CourseError(f'{at}: arc needs radius > 0 m and 0 < |angle| <= 360 deg, got '
                                  f'radius {r}, angle {deg}')
            k = math.copysign(1.0 / r, deg)
            piece = Piece('arc', x, y, h, r * math.radians(abs(deg)), k,
                          f'segment {i} (arc)', 'curve', k)
            raw.append(('arc', r, deg))
        else:
            raise CourseError(f'{at}: {seg!r} is not a segment; each is `line: L` [m] or '
                              f'`arc: {{radius: R, angle: DEG}}` [m, deg]')
        pieces.append(piece)
        x, y, h = piece.end
    oval = None
    s = data['start']
    if (len(raw) == 4 and s['heading'] == 0.0 and raw[0] == raw[2] and raw[0][0] == 'line'
            and raw[1] == raw[3] and raw[1][0] == 'arc' and raw[1][2] == 180.0):
        oval = (raw[0][1], raw[1][1], float(s['x']), float(s['y']))
    return pieces, oval


def _check_join(pieces, p: Path, where) -> None:
    x0, y0, h0 = pieces[0].x0, pieces[0].y0, pieces[0].heading0
    x1, y1, h1 = pieces[-1].end
    gap = math.hypot(x1 - x0, y1 - y0)
    dh = abs((h1 - h0 + math.pi) % (2.0 * math.pi) - math.pi)
    if gap > JOIN_TOLERANCE or dh > JOIN_HEADING_TOLERANCE:
        raise CourseError(
            f'{where("segments")}: the segments do not join: {pieces[-1].label} ends at '
            f'({x1:.4f}, {y1:.4f}) m heading {math.degrees(h1):.2f} deg, {gap:.4f} m and '
            f'{math.degrees(dh):.2f} deg from the start ({x0:.4f}, {y0:.4f}) m heading '
            f'{math.degrees(h0):.2f} deg; closed: true needs them to meet (or set closed: false)')


def _polyline(name: Any, closed: bool, p: Path, where: str) -> list[Piece]:
    if not isinstance(name, str) or not name:
        raise CourseError(f'{where}: polyline must name a CSV file of x,y rows [m]')
    csv_path = (p.parent / name).resolve()
    try:
        text = csv_path.read_text()
    except OSError as exc:
        raise CourseError(f'{where}: cannot read polyline {csv_path}: {exc.strerror}') from None
    pts, rows = [], []
    for line_no, row in enumerate(csv.reader(text.splitlines()), start=1):
        cells = [c.strip() for c in row]
        if not cells or not any(cells) or cells[0].startswith('#'):
            continue
        if not pts and [c.lower() for c in cells] == ['x', 'y']:
            continue
        try:
            xy = [float(c) for c in cells]
        except ValueError:
            xy = []
        if len(xy) != 2 or not all(map(math.isfinite, xy)):
            raise CourseError(f'{csv_path}:{line_no}: expected two numbers x,y [m], got {",".join(row)!r}')
        if pts and math.dist(pts[-1], xy) < REPEAT_TOLERANCE:
            raise CourseError(f'{csv_path}:{line_no}: row repeats the point ({xy[0]}, {xy[1]}) of '
                              f'line {rows[-1]}; remove one of them')
        pts.append(xy)
        rows.append(line_no)
    if closed and len(pts) > 1 and math.dist(pts[0], pts[-1]) < REPEAT_TOLERANCE:
        pts.pop()
        rows.pop()
    if len(pts) < (3 if closed else 2):
        raise CourseError(f'{csv_path}: a polyline needs at least {3 if closed else 2} points, '
                          f'got {len(pts)}')
    a = np.array(pts)
    b = np.roll(a, -1, axis=0) if closed else a[1:]
    a = a[:len(b)]
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    heading = np.arctan2(d[:, 1], d[:, 0])
    # turn at each vertex over the mean length of its two pieces: the sampled curve's curvature
    turn = np.zeros(len(b) + 1)
    bend = (np.diff(heading) + math.pi) % (2.0 * math.pi) - math.pi
    turn[1:-1] = bend / (0.5 * (length[:-1] + length[1:]))
    if closed:
        last = (heading[0] - heading[-1] + math.pi) % (2.0 * math.pi) - math.pi
        turn[0] = turn[-1] = last / (0.5 * (length[-1] + length[0]))
    pieces = []
    for i in range(len(b)):
        k0, k1 = turn[i], turn[i + 1]
        k = k0 if abs(k0) >= abs(k1) else k1
        j = (i + 1) % len(rows)
        pieces.append(Piece('line', float(a[i, 0]), float(a[i, 1]), float(heading[i]),
                            float(length[i]), 0.0, f'row {rows[i]} to {rows[j]} of {csv_path.name}',
                            'curve' if abs(k) > STRAIGHT_CURVATURE else 'straight', float(k)))
    return pieces


def _samples(pieces) -> tuple[np.ndarray, np.ndarray]:
    """Points along the chain (lines by their ends, arcs every CROSSING_SAMPLE m) and, per
    point, the piece it begins."""
    pts, owner = [], []
    for i, q in enumerate(pieces):
        n = 1 if q.curvature == 0.0 else max(2, int(math.ceil(q.length / CROSSING_SAMPLE)))
        for t in np.linspace(0.0, q.length, n, endpoint=False):
            pts.append(q.pose_at(float(t))[:2])
            owner.append(i)
    pts.append(pieces[-1].end[:2])
    owner.append(len(pieces) - 1)
    return np.array(pts), np.array(owner)


def _check_crossings(pieces, closed: bool, p: Path) -> None:
    """Refuse a centreline that crosses or touches itself: two chords more than
    ``CROSSING_SKIP`` m apart along the path closer than ``CROSSING_CLEARANCE`` m (chunked
    all-pairs test)."""
    pts, owner = _samples(pieces)
    a, b = pts[:-1], pts[1:]
    own = owner[:-1]
    ends = np.cumsum(np.hypot(*(b - a).T))   # chord k spans [ends[k-1], ends[k]] along the path
    starts = np.concatenate([[0.0], ends[:-1]])
    total = ends[-1]
    n = len(a)
    for lo in range(0, n, 128):
        i = np.arange(lo, min(n, lo + 128))
        si, ei = starts[i][:, None], ends[i][:, None]
        sj, ej = starts[None, :], ends[None, :]
        gap = np.maximum(0.0, np.maximum(sj - ei, si - ej))     # along the path between them
        if closed:
            gap = np.minimum(gap, np.maximum(0.0, np.minimum(si + total - ej, sj + total - ei)))
        far = gap > CROSSING_SKIP
        dist = _segment_distance(a[i][:, None, :], b[i][:, None, :], a[None], b[None])
        hit = far & (dist < CROSSING_CLEARANCE)
        if hit.any():
            pairs = np.argwhere(hit)
            other = [(u, v) for u, v in pairs if own[lo + u] != own[v]]  # name two pieces if any
            ii, jj = other[0] if other else pairs[0]
            first, second = sorted((pieces[own[lo + ii]], pieces[own[jj]]),
                                   key=lambda q: pieces.index(q))
            x, y = a[lo + ii]
            raise CourseError(f'{p}: the centreline crosses itself: {second.label} meets '
                              f'{first.label} near ({x:.3f}, {y:.3f}) m; a course may not cross '
                              f'or touch itself (parts closer than {CROSSING_CLEARANCE * 1e3:g} mm)')


def _segment_distance(p1, p2, q1, q2) -> np.ndarray:
    """Distance [m] between segments p1-p2 and q1-q2 (broadcast arrays (..., 2)): 0 where
    they cross, else the nearest of the four end-to-segment distances."""
    def orient(a, b, c):
        return np.sign((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
                       - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))

    def point_seg(c, a, b):
        ab = b - a
        t = np.clip(((c - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0.0, 1.0)
        return np.hypot(*np.moveaxis(c - (a + t[..., None] * ab), -1, 0))
    cross = ((orient(p1, p2, q1) * orient(p1, p2, q2) < 0)
             & (orient(q1, q2, p1) * orient(q1, q2, p2) < 0))
    d = np.minimum(np.minimum(point_seg(q1, p1, p2), point_seg(q2, p1, p2)),
                   np.minimum(point_seg(p1, q1, q2), point_seg(p2, q1, q2)))
    return np.where(cross, 0.0, d)
