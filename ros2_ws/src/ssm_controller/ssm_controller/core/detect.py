"""Tape detection: sub-pixel tape centre on the reference row of a mono8 frame.

Only a band of rows around the reference row (the principal point row cy, the centre row)
is used, where the tape is near and seen well. Per frame:

1. threshold T between tape and floor: Otsu on the band, or a fixed level;
2. contrast check: mean of the pixels above T minus mean of those below must reach
   ``min_contrast`` [DN], else there is no tape (uniform floor, noise);
3. rows with between ``min_stripe_px`` and ``max_stripe_px`` pixels above T are stripe
   rows; in each, the centroid of the weights ``max(I - F, 0)``, F = floor mean +
   ``noise_margin`` x floor standard deviation, is the sub-pixel tape centre (partly covered
   edge pixels count with their coverage, so it is unbiased up to ~0.01 px);
4. a least-squares polynomial ``u = u_ref + slope * (v - cy) [+ c2 * (v - cy)^2]`` through
   the stripe rows' centroids, each row weighted by its mass (``fit_order`` 2 by default: a
   curve's tape is bent in the image, and a line through the 34-row band misses it by up
   to ~1 px at large offsets), evaluated at the
   reference row: ``offset_px = u_ref - cx``; the tape's image direction there is
   ``angle = atan(slope)`` (0 = vertical, positive when the far end leans left).

Frames with too few stripe rows (fraction < ``min_quality``) give ``found=False`` with NaN
offset: a missing tape is never reported as offset 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ssm_controller.core import stripe_kernel
from ssm_controller.core.errors import EmptyImageError, ImageDtypeError, ImageShapeError
from ssm_controller.core.geometry import Intrinsics, bearing_from_offset
from ssm_controller.core.params import ControllerParams

_NAN = float('nan')


def use_one_opencv_thread() -> None:
    """Make OpenCV run every call on the calling thread (``cv2.setNumThreads(1)``).

    A detection is a handful of OpenCV calls on a 34 x 128 band, too small to gain from
    OpenCV's parallel_for thread pool. With the pool on, its workers spin on sched_yield
    between the calls: the detection burns about twice its wall time in CPU, and on a
    2-core machine that CPU is taken from the other nodes of the graph. The setting is
    process-wide; the controller node's process does nothing else with OpenCV.
    """
    if cv2.getNumThreads() != 1:
        cv2.setNumThreads(1)


@dataclass(frozen=True)
class Detection:
    """Result of one frame.

    Attributes:
        found: True when the tape was seen in the band.
        offset_px: tape centre column minus cx on the reference row [px], NaN if not found.
        bearing: floor bearing of that tape point relative to the arm [rad], positive left,
            NaN if not found.
        angle: tape direction in the image [rad], 0 vertical, positive when its far (upper)
            end leans left; NaN if not found.
        quality: fraction of band rows with a complete stripe (not cut by the image border)
            [0..1]; 0 if not found.
        rows: number of band rows with a stripe.
        threshold: tape/floor threshold used [DN].
        contrast: mean tape level minus mean floor level in the band [DN].
    """

    found: bool
    offset_px: float
    bearing: float
    angle: float
    quality: float
    rows: int = 0
    threshold: float = _NAN
    contrast: float = 0.0


class TapeDetector:
    """Finds the tape in frames of a known size.

    Args:
        params: controller parameters (``detect.*``, camera mounting, fallback intrinsics).
        intrinsics: intrinsics from CameraInfo; the fallback parameters if None.
    """

    def __init__(self, params: ControllerParams, intrinsics: Intrinsics | None = None) -> None:
        use_one_opencv_thread()
        stripe_kernel.warm_up()
        self.params = params
        self._luts: dict[int, np.ndarray] = {}
        self.set_intrinsics(intrinsics if intrinsics is not None else Intrinsics(
            params.focal_px, params.cx, params.cy, params.image_width, params.image_height))

    @property
    def intrinsics(self) -> Intrinsics:
        """Intrinsics in use."""
        return self._intr

    def set_intrinsics(self, intrinsics: Intrinsics) -> None:
        """Use new intrinsics (e.g. from CameraInfo); frames must then have their size."""
        self._intr = intrinsics
        self._layout()

    def set_params(self, params: ControllerParams) -> None:
        """Use new parameters (the intrinsics in use are kept)."""
        self.params = params
        self._layout()

    def _layout(self) -> None:
        k, half = self._intr, self.params.detect.band_half_rows
        self._r0 = max(0, math.ceil(k.cy - half - 0.5))
        self._r1 = min(k.height - 1, math.floor(k.cy + half + 0.5))
        rows = np.arange(self._r0, self._r1 + 1, dtype=np.float64)
        dv = rows - k.cy
        self._vpow = np.stack([dv ** p for p in range(5)], axis=1)  # rows x [dv^0 .. dv^4]
        self._cols = np.stack([np.ones(k.width), np.arange(k.width)], axis=1).astype(np.float32)

    def check_image(self, img: np.ndarray) -> None:
        """Raise the specific ``ImageError`` unless ``img`` is a mono8 frame of the expected size."""
        k = self._intr
        if not isinstance(img, np.ndarray) or img.size == 0:
            raise EmptyImageError(f'expected a non-empty {k.height} x {k.width} uint8 array, got '
                                  f'{type(img).__name__} of size {getattr(img, "size", 0)}')
        if img.dtype != np.uint8:
            raise ImageDtypeError(f'expected a mono8 (uint8) frame, got dtype {img.dtype}')
        if img.shape != (k.height, k.width):
            raise ImageShapeError(f'expected a {k.height} x {k.width} single-channel frame (rows x '
                                  f'columns, as in CameraInfo), got shape {img.shape}')

    def detect(self, img: np.ndarray) -> Detection:
        """Find the tape in ``img`` (uint8, height x width) and measure its offset and bearing."""
        self.check_image(img)
        d = self.params.detect
        band = np.ascontiguousarray(img[self._r0:self._r1 + 1])
        if d.threshold_mode == 'otsu':
            thr, mask = cv2.threshold(band, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
        else:
            thr, mask = cv2.threshold(band, d.fixed_threshold, 255, cv2.THRESH_BINARY)
        n_hi = cv2.countNonZero(mask)
        if n_hi == 0 or n_hi == mask.size:
            return Detection(False, _NAN, _NAN, _NAN, 0.0, 0, float(thr), 0.0)
        floor_mean, floor_std = cv2.meanStdDev(band, mask=cv2.bitwise_not(mask))
        contrast = cv2.mean(band, mask)[0] - float(floor_mean[0, 0])
        if contrast < d.min_contrast:
            return Detection(False, _NAN, _NAN, _NAN, 0.0, 0, float(thr), contrast)
        # weights: grey level above the floor (+ noise margin), so partly covered edge pixels
        # count with their coverage and the centroid is unbiased
        level = float(floor_mean[0, 0]) + d.noise_margin * float(floor_std[0, 0])
        floor = min(255, int(math.ceil(level)))
        n_rows = band.shape[0]
        fused = stripe_kernel.use_kernel()
        if fused:    # the numpy path below in one pass, the same numbers
            n, cut, m0, m1, m2, m3, m4, r0, r1, r2 = stripe_kernel.stripe_moments(
                band, mask, floor, d.min_stripe_px, d.max_stripe_px, self._vpow)
            moments = [[m0, m1, m2, m3, m4], [r0, r1, r2]]
        else:
            counts = cv2.reduce(mask, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel()  # 255 x count
            stripe = (counts >= 255 * d.min_stripe_px) & (counts <= 255 * d.max_stripe_px)
            n = int(np.count_nonzero(stripe))
            cut = int(np.count_nonzero(stripe & ((mask[:, 0] | mask[:, -1]) > 0)))
        if n < d.fit_order + 1 or n < d.min_quality * n_rows:
            return Detection(False, _NAN, _NAN, _NAN, 0.0, n, float(thr), contrast)
        if not fused:
            weights = cv2.LUT(band, self._floor_lut(floor))       # float32
            sums = weights @ self._cols                           # per row: [sum w, sum w*u]
            sums *= stripe[:, None]
            moments = (sums.T @ self._vpow).tolist()              # [[sum w dv^k], [sum w u dv^k]]
        fit = _fit(moments[0], moments[1], d.fit_order)
        if fit is None:
            return Detection(False, _NAN, _NAN, _NAN, 0.0, n, float(thr), contrast)
        u_ref, slope = fit
        quality = float(n - cut) / n_rows
        k = self._intr
        offset = u_ref - k.cx
        bearing = bearing_from_offset(offset, k.fx, self.params.camera_height, self.params.look_ahead)
        return Detection(True, offset, bearing, math.atan(slope), quality, n, float(thr), contrast)

    def _floor_lut(self, level: int) -> np.ndarray:
        """``max(I - level, 0)`` for I = 0..255, as float32 (cv2.LUT then gives float32 weights,
        the exact integers the uint8 table gave, without a separate conversion pass)."""
        lut = self._luts.get(level)
        if lut is None:
            lut = np.clip(np.arange(256) - level, 0, 255).astype(np.uint8).astype(np.float32)
            self._luts[level] = lut
        return lut


def _fit(m: list[float], r: list[float], order: int) -> tuple[float, float] | None:
    """Weighted least-squares polynomial u(dv) of ``order`` 1 or 2 through the row centroids.

    Row i has centroid u_i = S1_i / S0_i and weight S0_i (its mass), so the normal
    equations need only ``m[k] = sum S0_i dv_i^k`` (k = 0..4) and ``r[k] = sum S1_i dv_i^k``
    (k = 0..2). Returns (u at dv = 0 [px], du/dv at dv = 0 [-]) or None if not determined.
    """
    if order == 1:
        det = m[0] * m[2] - m[1] * m[1]
        if det <= 1e-9 * m[0] * m[2]:
            return None
        return (r[0] * m[2] - r[1] * m[1]) / det, (m[0] * r[1] - m[1] * r[0]) / det
    a00, a01, a02, a12, a22 = m[0], m[1], m[2], m[3], m[4]   # symmetric Hankel matrix
    a11 = a02
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    if det <= 1e-9 * a00 * a11 * a22:
        return None
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    u0 = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det
    du = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det
    return u0, du
