"""Synthetic mono8 frames of a straight stripe, for tests, benchmarks and checking a camera.

Independent of any simulator: a stripe of given width whose centre passes through column
``u0`` on row ``v_ref`` and leans by ``angle`` (0 vertical, positive when the upper end
leans left, the detector's convention), drawn with exact per-row pixel-area coverage.
"""
from __future__ import annotations

import math

import numpy as np


def stripe_frame(u0: float, *, angle: float = 0.0, width_px: float = 12.0, v_ref: float = 63.5,
                 size: tuple[int, int] = (128, 128), floor: float = 20.0, tape: float = 230.0,
                 rows: tuple[int, int] | None = None, noise_sigma: float = 0.0,
                 seed: int = 0) -> np.ndarray:
    """Frame (height x width uint8) with the stripe centred at column ``u0`` [px] on ``v_ref``.

    Args:
        angle: stripe direction [rad]; its centre is at ``u0 + tan(angle) * (v - v_ref)``.
        width_px: stripe width measured along a row [px].
        floor, tape: grey levels [DN].
        rows: (first, last) rows that show the stripe (inclusive); all rows if None.
        noise_sigma: additive Gaussian noise [DN] from ``default_rng(seed)``.
    """
    h, w = size
    v = np.arange(h, dtype=float)[:, None]
    u = np.arange(w, dtype=float)[None, :]
    centre = u0 + math.tan(angle) * (v - v_ref)
    lo = np.maximum(u - 0.5, centre - width_px / 2.0)
    hi = np.minimum(u + 0.5, centre + width_px / 2.0)
    cover = np.clip(hi - lo, 0.0, 1.0)
    if rows is not None:
        keep = (v >= rows[0]) & (v <= rows[1])
        cover = np.where(keep, cover, 0.0)
    img = floor + (tape - floor) * cover
    if noise_sigma > 0.0:
        img = img + np.random.default_rng(seed).normal(0.0, noise_sigma, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def blank_frame(level: float = 20.0, *, size: tuple[int, int] = (128, 128), noise_sigma: float = 0.0,
                seed: int = 0) -> np.ndarray:
    """Frame without tape: uniform floor ``level`` [DN] with optional Gaussian noise."""
    img = np.full(size, float(level))
    if noise_sigma > 0.0:
        img = img + np.random.default_rng(seed).normal(0.0, noise_sigma, size)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
