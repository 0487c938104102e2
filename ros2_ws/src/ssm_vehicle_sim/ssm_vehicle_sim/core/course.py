"""The taped oval test course: two semicircles joined by two straights.

Frame ``course``: x right, y up, laps counter-clockwise. Defaults (NOTES.md, Geometry):
bottom straight on y = -0.5 m from x = -0.5 m to 0.2 m, semicircle centres (-0.5, 0) m and
(0.2, 0) m, radius 0.5 m, tape 0.02 m wide. Progress ``s`` [m] along the centreline is 0 at
the start point A = (-0.5, -0.5) m (the left end of the bottom straight) and grows in the
driving direction; one lap is 2 x 0.7 + 2 pi x 0.5 = 4.5416 m.

Signed distance to the centreline is positive outside the loop (right of the driving
direction) and negative inside. All functions take floats or numpy arrays (vectorised, so
the camera can evaluate every pixel's ground point at once).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ssm_vehicle_sim.core.errors import CourseError

SegmentKind = Literal['straight', 'curve']


def in_gaps(gaps, s):
    """True where progress ``s`` [m] (scalar or array) lies in one of the covered stretches
    ``gaps`` (``(start, end)`` pairs [m]); the one rule of both course kinds."""
    s = np.asarray(s)
    out = np.zeros(s.shape, dtype=bool)
    for a, b in gaps:
        out |= (s >= a) & (s < b)
    return out if out.ndim else bool(out)


@dataclass(frozen=True)
class Segment:
    """One segment of a course: its kind, index among segments of that kind, and its
    progress interval ``[start, end)`` [m]."""

    kind: SegmentKind
    index: int
    start: float
    end: float


@dataclass(frozen=True)
class Course:
    """Geometry of the oval.

    Attributes:
        straight_length: length of each straight [m].
        radius: radius of the semicircles' centreline [m].
        start_x: x of the start point A, left end of the bottom straight [m].
        start_y: y of the start point A [m].
        tape_width: width of the white tape [m].
        gaps: progress intervals ``(s_start, s_end)`` [m] where the tape is covered.
    """

    straight_length: float = 0.7
    radius: float = 0.5
    start_x: float = -0.5
    start_y: float = -0.5
    tape_width: float = 0.02
    gaps: tuple[tuple[float, float], ...] = field(default=())

    def __post_init__(self) -> None:
        if not (self.straight_length >= 0.0 and self.radius > 0.0 and self.tape_width > 0.0):
            raise CourseError('course needs straight_length >= 0, radius > 0 and tape_width > 0 [m]')
        for a, b in self.gaps:
            if not (0.0 <= a < b <= self.lap_length):
                raise CourseError(f'tape gap ({a}, {b}) must satisfy 0 <= start < end <= lap length '
                                  f'{self.lap_length:.4f} m')

    # --- derived geometry -------------------------------------------------------------
    @property
    def lap_length(self) -> float:
        """Length of one lap of the centreline [m]."""
        return 2.0 * self.straight_length + 2.0 * math.pi * self.radius

    @property
    def centre_y(self) -> float:
        """y of both semicircle centres [m]."""
        return self.start_y + self.radius

    @property
    def left_centre_x(self) -> float:
        """x of the left semicircle's centre [m]."""
        return self.start_x

    @property
    def right_centre_x(self) -> float:
        """x of the right semicircle's centre [m]."""
        return self.start_x + self.straight_length

    def segment_bounds(self) -> tuple[float, float, float, float]:
        """Progress [m] where the right curve, top straight, left curve and lap end begin."""
        ls, arc = self.straight_length, math.pi * self.radius
        return ls, ls + arc, 2 * ls + arc, 2 * ls + 2 * arc

    @property
    def closed(self) -> bool:
        """The oval is a loop (course files may also describe open paths)."""
        return True

    def segment_table(self) -> tuple[Segment, ...]:
        """Bottom straight, right curve, top straight, left curve, in driving order."""
        s1, s2, s3, lap = self.segment_bounds()
        return (Segment('straight', 0, 0.0, s1), Segment('curve', 0, s1, s2),
                Segment('straight', 1, s2, s3), Segment('curve', 1, s3, lap))

    def max_curvature(self) -> tuple[float, str]:
        """Largest |curvature| [1/m] of the centreline and where (the semicircles)."""
        return 1.0 / self.radius, 'the semicircles'

    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box of the centreline: x_min, y_min, x_max, y_max [m]."""
        return (self.left_centre_x - self.radius, self.start_y,
                self.right_centre_x + self.radius, self.start_y + 2.0 * self.radius)

    # --- queries ----------------------------------------------------------------------
    def signed_distance(self, x, y):
        """Distance from (x, y) [m] to the centreline [m]; positive outside the loop.

        Two Python floats take a scalar path (the renderer asks once per frame) with the
        same result, bit for bit, as the array path (numpy's hypot, not math's).
        """
        if type(x) is float and type(y) is float:
            dy = y - self.centre_y
            if x < self.left_centre_x:
                return float(np.hypot(x - self.left_centre_x, dy)) - self.radius
            if x > self.right_centre_x:
                return float(np.hypot(x - self.right_centre_x, dy)) - self.radius
            return abs(dy) - self.radius
        x = np.asarray(x)
        y = np.asarray(y)
        dy = y - self.centre_y
        xl, xr = self.left_centre_x, self.right_centre_x
        d_straight = np.abs(dy) - self.radius
        d_left = np.hypot(x - xl, dy) - self.radius
        d_right = np.hypot(x - xr, dy) - self.radius
        out = np.where(x < xl, d_left, np.where(x > xr, d_right, d_straight))
        return out if out.ndim else float(out)

    def progress(self, x, y):
        """Progress [m] in [0, lap_length) of the centreline point nearest to (x, y).

        Two finite Python floats take a scalar path (the plant's lap counter calls this
        every step) with the same result, bit for bit, as the array path.
        """
        if type(x) is float and type(y) is float and math.isfinite(x) and math.isfinite(y):
            return self._progress_scalar(x, y)
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        ls, r = self.straight_length, self.radius
        xl, xr, yc = self.left_centre_x, self.right_centre_x, self.centre_y
        s1, s2, s3, lap = self.segment_bounds()
        bottom = y < yc
        s_straight = np.where(bottom, np.clip(x - xl, 0.0, ls), s2 + np.clip(xr - x, 0.0, ls))
        # angle measured counter-clockwise from straight down (-y) around each centre
        a_right = np.arctan2(x - xr, -(y - yc))       # 0 at bottom, pi at top (x > xr side)
        a_left = np.arctan2(-(x - xl), (y - yc))      # 0 at top, pi at bottom (x < xl side)
        s_right = s1 + r * np.clip(a_right, 0.0, math.pi)
        s_left = s3 + r * np.clip(a_left, 0.0, math.pi)
        s = np.where(x > xr, s_right, np.where(x < xl, s_left, s_straight))
        s = np.mod(s, lap)
        return s if s.ndim else float(s)

    def _progress_scalar(self, x: float, y: float) -> float:
        """:meth:`progress` of one finite point (x, y) [m], in plain floats.

        Only the branch ``np.where`` would select is evaluated, with the same operations:
        ``np.clip`` as ``min(max(v, lo), hi)`` in numpy's order, the angle with
        ``np.arctan2`` itself (numpy's SIMD arctan2 may differ from ``math.atan2`` in the
        last bit) and ``np.mod`` as Python's ``%`` (both floor-modulo from ``fmod``).
        """
        ls, r = self.straight_length, self.radius
        xl, xr, yc = self.left_centre_x, self.right_centre_x, self.centre_y
        s1, s2, s3, lap = self.segment_bounds()
        if x > xr:
            a = float(np.arctan2(x - xr, -(y - yc)))
            s = s1 + r * _clip(a, 0.0, math.pi)
        elif x < xl:
            a = float(np.arctan2(-(x - xl), (y - yc)))
            s = s3 + r * _clip(a, 0.0, math.pi)
        elif y < yc:
            s = _clip(x - xl, 0.0, ls)
        else:
            s = s2 + _clip(xr - x, 0.0, ls)
        return s % lap

    def pose_at(self, s: float) -> tuple[float, float, float]:
        """Centreline point (x [m], y [m]) and driving direction [rad] at progress ``s`` [m]."""
        s = float(s) % self.lap_length
        s1, s2, s3, _ = self.segment_bounds()
        r, yc = self.radius, self.centre_y
        if s < s1:
            return self.start_x + s, self.start_y, 0.0
        if s < s2:
            a = (s - s1) / r
            return self.right_centre_x + r * math.sin(a), yc - r * math.cos(a), a
        if s < s3:
            return self.right_centre_x - (s - s2), yc + r, math.pi
        a = (s - s3) / r
        return self.left_centre_x - r * math.sin(a), yc + r * math.cos(a), math.pi + a

    def curvature_at(self, s: float) -> float:
        """Signed curvature [1/m] of the centreline at progress ``s``: 1/R in curves, else 0."""
        return 0.0 if self.segment_at(s)[0] == 'straight' else 1.0 / self.radius

    def segment_at(self, s: float) -> tuple[SegmentKind, int]:
        """Kind and index of the segment at progress ``s``: straights 0, 1 and curves 0, 1."""
        s = float(s) % self.lap_length
        s1, s2, s3, _ = self.segment_bounds()
        if s < s1:
            return 'straight', 0
        if s < s2:
            return 'curve', 0
        if s < s3:
            return 'straight', 1
        return 'curve', 1

    def in_gap(self, s):
        """True where progress ``s`` [m] lies in a covered stretch of tape."""
        return in_gaps(self.gaps, s)

    def centreline(self, n: int = 720) -> np.ndarray:
        """``n`` points (x, y) [m] evenly spaced along one lap, for drawing."""
        pts = [self.pose_at(s)[:2] for s in np.linspace(0.0, self.lap_length, n, endpoint=False)]
        return np.array(pts)


def _clip(v: float, lo: float, hi: float) -> float:
    """``np.clip(v, lo, hi)`` of a finite float: ``min(max(v, lo), hi)`` as numpy orders it."""
    v = v if v > lo else lo
    return v if v < hi else hi


class LapCounter:
    """Counts completed laps from a sequence of progress samples.

    A lap is completed each time progress wraps from the last quarter of the lap to the
    first quarter while moving forward; jumps backwards across the start do not count. On an
    open course (``course.closed`` False) progress does not wrap and no lap is ever completed;
    ``distance`` is then the progress gained since the first sample.
    """

    def __init__(self, course) -> None:
        self._lap = course.lap_length
        self._closed = bool(course.closed)
        self._last: float | None = None
        self.laps = 0
        self.distance = 0.0  # [m] travelled along the centreline, unwrapped

    def update(self, s: float) -> int:
        """Feed progress ``s`` [m]; return the number of completed laps so far."""
        if self._last is not None:
            ds = s - self._last
            if not self._closed:
                self.distance += ds
                self._last = s
                return self.laps
            if ds < -self._lap / 2:
                ds += self._lap
            elif ds > self._lap / 2:
                ds -= self._lap
            self.distance += ds
            self.laps = max(self.laps, int(math.floor(self.distance / self._lap + 1e-12)))
        self._last = s
        return self.laps

