"""Distance field of a file course: |distance| to the centreline and nearest progress on a grid.

A course from a file (``PathCourse``) has no closed form the renderer could evaluate per
pixel, and its exact distance (nearest of all pieces) costs per pixel what a whole frame may.
So the field is computed once per course: on a square grid of ``spacing`` metres covering
the centreline plus ``band`` metres, every cell within ``band`` of a piece holds its exact
unsigned distance [m] to the centreline and the progress [m] of the nearest point; the rest
hold ``far`` (> band). The renderer samples it per pixel with bilinear interpolation
(``cv2.remap``): within the band, away from the centreline itself, the distance is smooth
(curvature radius >= 0.3 m: interpolation error below h^2 / (8 R) = 0.4 um at 1 mm), and at
the centreline, where |d| has its kink, every pixel's tape overlap is saturated anyway
(|d| < t/2 - w/2).

Open ends are cut flat: a cell behind the start line whose nearest point is the start (or
beyond the end line, nearest the end) is ``far``, so the tape stops square at its ends as a
cut strip of tape does.
"""
from __future__ import annotations

import math

import numpy as np

from ssm_vehicle_sim.core.path_course import PathCourse

from ssm_camera.core import render_kernels

FIELD_SPACING = 0.001
"""Grid spacing of the field [m] (1 mm: about half a pixel's footprint on the floor)."""


class DistanceField:
    """Grid of |distance| [m] and nearest progress [m] of a ``PathCourse``.

    Attributes:
        x0, y0: course-frame position [m] of cell (row 0, column 0).
        spacing: cell size [m].
        dist: (rows, cols) float32 |distance| [m], ``far`` beyond the band.
        progress: (rows, cols) float32 progress [m] of the nearest centreline point.
        far: value of the cells beyond the band [m].
    """

    def __init__(self, course: PathCourse, band: float, spacing: float = FIELD_SPACING) -> None:
        h = float(spacing)
        bx0, by0, bx1, by1 = course.bounds()
        pad = band + 2.0 * h
        self.spacing = h
        self.x0, self.y0 = bx0 - pad, by0 - pad
        cols = int(math.ceil((bx1 + pad - self.x0) / h)) + 1
        rows = int(math.ceil((by1 + pad - self.y0) / h)) + 1
        self.far = float(band) + 1.0
        dist = np.full((rows, cols), np.inf)
        prog = np.zeros((rows, cols))
        for i, pts in _chunks(course):
            c0 = max(0, int(math.floor((pts[:, 0].min() - band - self.x0) / h)))
            c1 = min(cols, int(math.ceil((pts[:, 0].max() + band - self.x0) / h)) + 1)
            r0 = max(0, int(math.floor((pts[:, 1].min() - band - self.y0) / h)))
            r1 = min(rows, int(math.ceil((pts[:, 1].max() + band - self.y0) / h)) + 1)
            gx, gy = np.meshgrid(self.x0 + h * np.arange(c0, c1), self.y0 + h * np.arange(r0, r1))
            d, s = course.piece_nearest(i, gx.ravel(), gy.ravel())
            d, s = d.reshape(gx.shape), s.reshape(gx.shape)
            box_d, box_s = dist[r0:r1, c0:c1], prog[r0:r1, c0:c1]
            better = d < box_d
            box_d[better] = d[better]
            box_s[better] = s[better]
            if not course.closed and i in (0, len(course.pieces) - 1):
                self._cut_ends(course, gx, gy, s, box_d, better)
        dist[~(dist <= band)] = self.far
        # on the renderer's alignment (render_kernels.ALIGN), like every buffer cv2 reads
        self.dist = render_kernels.aligned_zeros(dist.shape, np.float32)
        self.dist[...] = dist
        self.progress = prog.astype(np.float32)

    @staticmethod
    def _cut_ends(course: PathCourse, gx, gy, s, box_d, better) -> None:
        """Cells of the first or last piece behind the start line / beyond the end line: no tape."""
        for at_end, x, y, hd in ((False, *course.start_pose), (True, *course.end_pose)):
            ahead = (gx - x) * math.cos(hd) + (gy - y) * math.sin(hd)
            cut = better & ((s >= course.lap_length) & (ahead > 0.0) if at_end
                            else (s <= 0.0) & (ahead < 0.0))
            box_d[cut] = np.inf

    @property
    def nbytes(self) -> int:
        """Memory of both grids [B]."""
        return self.dist.nbytes + self.progress.nbytes

    def grid_affine(self) -> tuple[float, float, float]:
        """(1 / spacing, x0, y0): grid column = (x - x0) / spacing, row = (y - y0) / spacing."""
        return 1.0 / self.spacing, self.x0, self.y0


CHUNK = 0.05
"""Longest stretch of centreline [m] per box of cells evaluated at once."""


def _chunks(course: PathCourse):
    """(piece index, points along a stretch of at most CHUNK m of it): the field's boxes are
    these stretches' bounding boxes plus the band, so only cells near the tape are computed."""
    for i, piece in enumerate(course.pieces):
        n = max(1, int(math.ceil(piece.length / CHUNK)))
        edges = np.linspace(0.0, piece.length, n + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            ts = np.linspace(a, b, 6)
            yield i, np.array([piece.pose_at(float(t))[:2] for t in ts])
