"""The detector's stripe rows and centroid moments in one compiled pass over the band.

After the threshold and the floor statistics (OpenCV: ``cv2.threshold`` with Otsu,
``cv2.meanStdDev``, ``cv2.mean``), :meth:`~ssm_controller.core.detect.TapeDetector.detect`
made about a dozen small numpy and OpenCV calls on the 34 x 128 band (row sums of the mask,
the stripe test, the weight table, two matrix products, the border test), each a few
microseconds of call overhead for little work. :func:`stripe_moments` does the same in one
loop compiled by numba (:mod:`ssm_common.jit`).

The results are the same numbers, not approximations: every quantity is an integer or a
sum of exact products. The weights ``max(I - level, 0)`` are integers, so the per-row sums
S0 = sum w and S1 = sum w u (u the column) are exact integers (below 2^24, the limit of the
float32 products the numpy path used). The moments sum S0 dv^k and S1 dv^k over the rows:
with the principal point on a half-pixel (cy = 63.5, the default of a 128-row frame) every
dv^k (k <= 4) is a multiple of 1/16 and every product and sum stays below 2^53, so float64
adds them without rounding, in any order. With another cy the two paths may differ in the
last bit; the detector is deterministic either way.
(tests/unit/controller/test_stripe_kernel.py compares the two on rendered and random bands.)

Where compiling is off (:mod:`ssm_common.jit`) the detector keeps its numpy path.
"""
from __future__ import annotations

import numpy as np

from ssm_common import jit


def stripe_moments(band: np.ndarray, mask: np.ndarray, level: int, min_px: int, max_px: int,
                   vpow: np.ndarray) -> tuple[int, int, float, float, float, float, float,
                                              float, float, float]:
    """``(stripe rows, stripe rows cut by the border, m0..m4, r0..r2)`` of a band.

    Args:
        band: the band rows of the frame, uint8 (rows x columns).
        mask: its threshold mask, uint8, 255 where the pixel is above the threshold.
        level: the weight floor [DN]: pixel weight ``min(max(I - level, 0), 255)``.
        min_px: fewest bright pixels of a stripe row; max_px: most.
        vpow: float64 (rows x 5), row i: ``dv_i^0 .. dv_i^4``, dv the row minus cy [px].

    ``m_k = sum over stripe rows of S0 dv^k``, ``r_k = sum S1 dv^k`` with ``S0 = sum w``,
    ``S1 = sum w u`` over the row's pixels (u the column index) [as ``detect._fit`` wants].
    """
    rows, cols = band.shape
    n = cut = 0
    m0 = m1 = m2 = m3 = m4 = r0 = r1 = r2 = 0.0
    for i in range(rows):
        bright = 0
        for u in range(cols):
            if mask[i, u] != 0:
                bright += 1
        if bright < min_px or bright > max_px:
            continue
        n += 1
        if mask[i, 0] != 0 or mask[i, cols - 1] != 0:
            cut += 1
        s0 = s1 = 0
        for u in range(cols):
            w = np.int64(band[i, u]) - level
            if w > 0:
                if w > 255:
                    w = 255
                s0 += w
                s1 += w * u
        f0, f1 = float(s0), float(s1)
        m0 += f0 * vpow[i, 0]
        m1 += f0 * vpow[i, 1]
        m2 += f0 * vpow[i, 2]
        m3 += f0 * vpow[i, 3]
        m4 += f0 * vpow[i, 4]
        r0 += f1 * vpow[i, 0]
        r1 += f1 * vpow[i, 1]
        r2 += f1 * vpow[i, 2]
    return n, cut, m0, m1, m2, m3, m4, r0, r1, r2


jit.register(__name__, stripe_moments=stripe_moments)


def use_kernel() -> bool:
    """Whether :func:`stripe_moments` is machine code (``ssm_common.jit.activate``); else the
    detector keeps its numpy path, faster than this loop interpreted."""
    return jit.active()


def warm_up() -> None:
    """Load (or compile) the loop now with the detector's argument types (no-op without numba)."""
    if jit.active():
        b = np.zeros((1, 2), np.uint8)
        stripe_moments(b, b.copy(), 0, 0, 1, np.zeros((1, 5), np.float64))
