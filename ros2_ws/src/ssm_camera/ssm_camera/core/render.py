"""Renderer of the taped course as seen by the arm camera: 128 x 128 mono8 frames.

Per pixel, the floor point of its centre ray (precomputed in the camera body frame by
``CameraModel.ground_rays``) is moved into the course frame by the pose (one 2D rotation +
translation, ``cv2.transform``). Its distance ``d`` to the centreline has the closed form
of ``Course.signed_distance``: the oval's centreline is the set of points at distance R from
the segment joining the two semicircle centres, so ``d = |p - clamp(p, segment)| - R``.

Anti-aliasing: the pixel's floor footprint is treated as an interval of width ``w`` (its
lateral footprint width, precomputed) centred at ``d`` across the tape; the grey level is

    background + (tape - background) * |[d - w/2, d + w/2] n [-t/2, t/2]| / w

with t the tape width. The overlap has the closed form ``clip(t/2 + w/2 - |d|, 0,
2 min(w/2, t/2))``. Rays above the horizon show the background. Pixels whose floor point
lies in a tape gap (``Course.gaps``, by progress) show no tape; the progress test runs only
when a gap is within the camera's reach on the floor.

A course from a file (``PathCourse``) has no such closed form: its |d| per pixel is sampled
from a ``DistanceField`` computed once per course (``cv2.remap``, bilinear, of the grid
coordinates that one ``cv2.transform`` gives), and its gap test reads the field's nearest
progress; the rest (footprint overlap, grey levels, sensor effects) is the same.

A frame is a pure function of (course, model, pose): same inputs give the same bytes.
Optional sensor effects (``SensorEffects``) are seeded. A Renderer reuses scratch buffers,
so one instance must not render from two threads at once.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.path_course import PathCourse

from ssm_camera.core import render_kernels
from ssm_camera.core.camera import CameraModel
from ssm_camera.core.distance_field import DistanceField
from ssm_camera.core.errors import InvalidPoseError
from ssm_camera.core.sensor import SensorEffects


def use_one_opencv_thread() -> None:
    """Make OpenCV run every call on the calling thread (``cv2.setNumThreads(1)``).

    A frame is one cv2.transform and one cv2.magnitude over 128 x 128 points (plus the
    optional blur), too little to gain from OpenCV's parallel_for thread pool, whose
    workers spin on sched_yield between calls and on a 2-core machine take that CPU from
    the other nodes of the graph. The setting is process-wide; the camera node's process
    does nothing else with OpenCV.
    """
    if cv2.getNumThreads() != 1:
        cv2.setNumThreads(1)


class Renderer:
    """Draws the course for a camera pose.

    Args:
        course: the course geometry, tape width and gaps.
        model: the camera; its ``params`` also give the grey levels and sensor effects.
    """

    def __init__(self, course: Course | PathCourse, model: CameraModel) -> None:
        use_one_opencv_thread()
        render_kernels.warm_up()
        self.course = course
        self.model = model
        p = model.params
        self.shape = (model.intrinsics.height, model.intrinsics.width)
        self.background = float(p.background_level)
        self.tape = float(p.tape_level)
        self.effects = SensorEffects(p)
        rays = model.ground_rays
        n = rays.x.size
        valid = rays.valid.ravel()
        # floor points as an N x 1 x 2 float32 array for cv2.transform
        self._body = render_kernels.aligned_zeros((n, 1, 2), np.float32)
        self._body[:, 0, 0] = rays.x.ravel()
        self._body[:, 0, 1] = rays.y.ravel()
        half_w = np.where(valid, rays.footprint_width.ravel() * 0.5, 1.0).astype(np.float64)
        half_t = course.tape_width * 0.5
        self._reach = (half_t + half_w).astype(np.float32)           # t/2 + w/2 [m]
        self._cap = (2.0 * np.minimum(half_w, half_t)).astype(np.float32)  # largest overlap [m]
        slope = np.where(valid, (self.tape - self.background) / (2.0 * half_w), 0.0)
        self._slope = slope.astype(np.float32)                       # DN per metre of overlap
        self._grey_offset = np.float32(self.background + 0.5)         # + 0.5: truncation rounds
        self.field: DistanceField | None = None
        if isinstance(course, Course):
            # course frame shifted to the middle of the centre segment
            self._mid_x = 0.5 * (course.left_centre_x + course.right_centre_x)
            self._mid_y = course.centre_y
            self._half_len = np.float32(0.5 * course.straight_length)
            # the float32 radius, as a Python float for cv2.absdiff (its cv::Scalar is cast back)
            self._radius = float(np.float32(course.radius))
        else:  # a file course: the distance field, wide enough for the widest footprint
            self._mid_x = self._mid_y = 0.0
            band = float(np.max(self._reach[valid])) if valid.any() else half_t
            self.field = DistanceField(course, band + 0.002)
        # tape gaps: centreline samples of every gap (5 mm apart) and the camera's reach on the
        # floor, to skip the progress test when no gap is in view
        reach = float(np.max(np.hypot(rays.x, rays.y)[rays.valid])) if valid.any() else 0.0
        self._gap_reach = reach + 0.05 + 0.5 * course.tape_width
        # no valid pixel can overlap the tape when the camera is farther than this from the
        # centreline [m] (the floor reach plus the widest t/2 + w/2, and a margin)
        self._tape_reach = reach + (float(np.max(self._reach[valid])) if valid.any() else 0.0) + 0.05
        self._gap_points = _gap_samples(course, 0.005)
        if self.field is not None:  # camera farther than this from the field's box: nothing in view
            f = self.field
            self._box = (f.x0 - reach, f.y0 - reach, f.x0 + f.spacing * f.dist.shape[1] + reach,
                         f.y0 + f.spacing * f.dist.shape[0] + reach)
        self._overlap = render_kernels.aligned_zeros(n, np.float32)
        self._tmp = render_kernels.aligned_zeros(n, np.float32)
        # course-frame floor points (cv2.transform output, interleaved x, y) and views of them;
        # cv2.split would copy both planes at several times the cost of one np.copyto
        self._pts = render_kernels.aligned_zeros((n, 1, 2), np.float32)
        self._px = self._pts[:, 0, 0]
        self._py = self._pts[:, 0, 1]
        self._py_flat = render_kernels.aligned_zeros(n, np.float32)  # contiguous y for cv2.magnitude
        self._dist = render_kernels.aligned_zeros(n, np.float32)

    def render(self, x: float, y: float, theta: float, arm_angle: float, *,
               stamp_ns: int | None = None) -> np.ndarray:
        """Frame seen with the CG at (x, y) [m], yaw ``theta`` and arm angle ``arm_angle`` [rad].

        Args:
            stamp_ns: exposure stamp [ns]; keys the sensor noise of this frame when noise is on
                (ignored otherwise).

        Returns:
            A new (128, 128) uint8 array, row 0 farthest, column 0 left.
        """
        overlap = self.overlap(x, y, theta, arm_angle)
        if not self.effects.active:
            if render_kernels.use_kernels():
                frame = np.empty(overlap.size, np.uint8)
                render_kernels.grey_levels(overlap, self._slope, self._grey_offset, frame)
                return frame.reshape(self.shape)
            out = np.multiply(overlap, self._slope, out=self._tmp)
            out += self._grey_offset
            return out.astype(np.uint8).reshape(self.shape)
        if stamp_ns is not None and stamp_ns < 0:
            raise InvalidPoseError(f'stamp_ns = {stamp_ns} must be >= 0 [ns]')
        scene = overlap * self._slope + np.float32(self.background)
        return self.effects.apply(scene.reshape(self.shape), stamp_ns)

    def overlap(self, x: float, y: float, theta: float, arm_angle: float) -> np.ndarray:
        """Per-pixel overlap [m] of the footprint interval with the tape band, flat (H*W,).

        The returned array is a scratch buffer, overwritten by the next call.
        """
        for name, value in (('x', x), ('y', y), ('theta', theta), ('arm_angle', arm_angle)):
            if not math.isfinite(value):
                raise InvalidPoseError(f'{name} = {value!r} is not a finite number; render needs finite '
                                       'x, y [m], theta and arm_angle [rad]')
        lf = self.model.arm_offset
        psi = theta + arm_angle
        c, s = math.cos(psi), math.sin(psi)
        if self.field is not None:
            return self._overlap_field(x + lf * math.cos(theta), y + lf * math.sin(theta), c, s)
        tx = x + lf * math.cos(theta) - self._mid_x
        ty = y + lf * math.sin(theta) - self._mid_y
        ov = self._overlap
        if abs(self.course.signed_distance(tx + self._mid_x, ty + self._mid_y)) > self._tape_reach:
            ov.fill(0.0)  # nothing in view; also keeps float32 finite for absurd poses (1e300 m)
            return ov
        m = np.array([[c, -s, tx], [s, c, ty]])
        cv2.transform(self._body, m, self._pts)
        px, py = self._px, self._py
        if render_kernels.use_kernels():   # the numpy passes below, fused (render_kernels)
            ax = self._tmp
            render_kernels.segment_offsets(self._pts, self._half_len, ax, self._py_flat)
        else:
            ax = np.abs(px, out=self._tmp)
            ax -= self._half_len
            np.maximum(ax, 0.0, out=ax)
            np.copyto(self._py_flat, py)
        dist = cv2.magnitude(ax, self._py_flat, self._dist)  # distance to the centre segment [m]
        cv2.absdiff(dist, self._radius, dist)  # |d| = |dist - R| to the centreline [m]
        ov = self._clip_overlap(dist)
        if self._gap_points is not None:
            gx = self._gap_points[:, 0] - (tx + self._mid_x)
            gy = self._gap_points[:, 1] - (ty + self._mid_y)
            if np.min(gx * gx + gy * gy) <= self._gap_reach ** 2:
                self._apply_gaps(ov, px, py)
        return ov

    def _overlap_field(self, cx: float, cy: float, c: float, s: float) -> np.ndarray:
        """:meth:`overlap` of a file course: camera (pan axis) at (cx, cy) [m], arm heading
        (cos, sin) = (c, s); |d| from the distance field."""
        ov = self._overlap
        x_lo, y_lo, x_hi, y_hi = self._box
        if not (x_lo <= cx <= x_hi and y_lo <= cy <= y_hi):
            ov.fill(0.0)  # nothing in view; also keeps float32 finite for absurd poses
            return ov
        f = self.field
        k = 1.0 / f.spacing
        # body floor point -> grid (column, row) coordinates of the field in one affine map
        m = np.array([[c * k, -s * k, (cx - f.x0) * k], [s * k, c * k, (cy - f.y0) * k]])
        cv2.transform(self._body, m, self._pts)
        # image-shaped maps: remap works row block by row block, 4x faster than on N x 1
        cv2.remap(f.dist, self._pts.reshape(*self.shape, 2), None, cv2.INTER_LINEAR,
                  dst=self._dist.reshape(self.shape), borderMode=cv2.BORDER_CONSTANT,
                  borderValue=f.far)
        ov = self._clip_overlap(self._dist)
        if self._gap_points is not None:
            gx = self._gap_points[:, 0] - cx
            gy = self._gap_points[:, 1] - cy
            if np.min(gx * gx + gy * gy) <= self._gap_reach ** 2:
                idx = np.flatnonzero(ov > 0.0)
                rows, cols = f.progress.shape
                col = np.clip(np.rint(self._px[idx]), 0, cols - 1).astype(np.intp)
                row = np.clip(np.rint(self._py[idx]), 0, rows - 1).astype(np.intp)
                hidden = np.asarray(self.course.in_gap(f.progress[row, col]), dtype=bool)
                ov[idx[hidden]] = 0.0
        return ov

    def _clip_overlap(self, dist: np.ndarray) -> np.ndarray:
        """``clip(t/2 + w/2 - |d|, 0, cap)`` [m] per pixel into the overlap buffer."""
        ov = self._overlap
        if render_kernels.use_kernels():
            render_kernels.footprint_overlap(dist, self._reach, self._cap, ov)
            return ov
        np.subtract(self._reach, dist, out=ov)
        np.minimum(ov, self._cap, out=ov)
        np.maximum(ov, 0.0, out=ov)
        return ov

    def _apply_gaps(self, ov: np.ndarray, px: np.ndarray, py: np.ndarray) -> None:
        idx = np.flatnonzero(ov > 0.0)
        if idx.size == 0:
            return
        s = self.course.progress(px[idx].astype(np.float64) + self._mid_x,
                                 py[idx].astype(np.float64) + self._mid_y)
        hidden = np.asarray(self.course.in_gap(s), dtype=bool)
        ov[idx[hidden]] = 0.0


def _gap_samples(course: Course | PathCourse, spacing: float) -> np.ndarray | None:
    """Centreline points (x, y) [m] at most ``spacing`` [m] apart along every tape gap."""
    pts = []
    for a, b in course.gaps:
        n = max(2, int(math.ceil((b - a) / spacing)) + 1)
        pts.extend(course.pose_at(s)[:2] for s in np.linspace(a, b, n))
    return np.array(pts) if pts else None
