"""The renderer's per-pixel float32 passes, fused into loops compiled by numba.

:class:`~ssm_camera.core.render.Renderer` made a frame in about a dozen whole-array numpy
passes over its 16 384 pixels (``abs``, ``-``, ``maximum``, ``copyto``, ``-``, ``minimum``,
``maximum``, ``*``, ``+``, ``astype``), each a few microseconds, together a quarter of the
headless loop. The three functions here do the same element operations, in the same order
and in float32 as numpy does them (every scalar is a float32 too), in one loop each; OpenCV
keeps the passes it does itself (``cv2.transform``, ``cv2.magnitude``, ``cv2.absdiff``,
``cv2.remap``). Frames are byte-identical to the numpy passes'
(tests/unit/camera/test_render_kernels.py on random poses and courses); where compiling is
off (:mod:`ssm_common.jit`) the renderer uses the numpy passes.

The numpy semantics kept: ``np.maximum(a, b)`` is ``a if a > b or a is NaN else b`` and
``np.minimum(a, b)`` is ``a if a < b or a is NaN else b`` (so ``maximum(-0.0, 0.0)`` is
``0.0``, as numpy's vector loops give it); ``astype(np.uint8)`` truncates
(the values are in [0, 256): background and tape levels are 0..255 and the overlap is
clipped to the footprint).
"""
from __future__ import annotations

import numpy as np

from ssm_common import jit


ALIGN = 64
"""Byte alignment of every buffer OpenCV reads or writes in the renderer. With numpy's own
(16-byte) alignment, two renderers given the same pose and identical inputs to
``cv2.magnitude`` got distances 1 ulp apart in one element near the end of the buffer: where
OpenCV's vector loop ends and its scalar remainder begins depends on the addresses, and the
two parts round differently (found by tests/unit/camera/test_render_kernels.py). On one fixed
alignment a frame is a function of the pose alone, whatever the allocator did before."""


def aligned_zeros(shape: int | tuple[int, ...], dtype: type) -> np.ndarray:
    """A C-contiguous array of zeros whose data starts on an :data:`ALIGN`-byte boundary."""
    count = int(np.prod(shape))
    item = np.dtype(dtype).itemsize
    raw = np.zeros(count * item + ALIGN, np.uint8)
    start = (-raw.ctypes.data) % ALIGN
    return raw[start:start + count * item].view(dtype).reshape(shape)


def segment_offsets(pts: np.ndarray, half_len: np.float32, ax: np.ndarray,
                    py: np.ndarray) -> None:
    """``ax = max(|x| - half_len, 0)``, ``py = y`` for the points ``pts`` (N x 1 x 2 float32,
    centre-segment frame [m]): the distance of each point from the oval's centre segment
    along it, and across it, for ``cv2.magnitude``."""
    zero = np.float32(0.0)
    for i in range(pts.shape[0]):
        a = abs(pts[i, 0, 0]) - half_len
        ax[i] = a if (a > zero or a != a) else zero
        py[i] = pts[i, 0, 1]


def footprint_overlap(dist: np.ndarray, reach: np.ndarray, cap: np.ndarray,
                      out: np.ndarray) -> None:
    """``out = clip(reach - dist, 0, cap)`` [m] per pixel (float32): the overlap of each
    pixel's footprint with the tape, from its floor point's |distance| to the centreline."""
    zero = np.float32(0.0)
    for i in range(dist.shape[0]):
        o = reach[i] - dist[i]
        c = cap[i]
        o = o if (o < c or o != o) else c
        out[i] = o if (o > zero or o != o) else zero


def grey_levels(overlap: np.ndarray, slope: np.ndarray, offset: np.float32,
                frame: np.ndarray) -> None:
    """``frame = uint8(overlap * slope + offset)`` (float32 arithmetic, truncating cast):
    the mono8 frame, ``offset`` = background level + 0.5 so that truncation rounds."""
    for i in range(overlap.shape[0]):
        frame[i] = np.uint8(overlap[i] * slope[i] + offset)


jit.register(__name__, segment_offsets=segment_offsets, footprint_overlap=footprint_overlap,
             grey_levels=grey_levels)


def use_kernels() -> bool:
    """Whether the loops above are machine code (``ssm_common.jit.activate``); else the
    renderer keeps its numpy passes, which are faster than these loops interpreted."""
    return jit.active()


def warm_up() -> None:
    """Load (or compile) the three loops now, with the argument types the renderer passes
    (a few ms once per process after numba's own start; a no-op without numba)."""
    if not jit.active():
        return
    f = np.zeros(1, np.float32)
    segment_offsets(np.zeros((1, 1, 2), np.float32), np.float32(0.0), f, f.copy())
    footprint_overlap(f, f.copy(), f.copy(), f.copy())
    grey_levels(f, f.copy(), np.float32(0.5), np.zeros(1, np.uint8))
