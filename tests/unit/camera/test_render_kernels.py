"""The renderer's fused per-pixel loops (core.render_kernels) give the numpy passes' bytes."""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from ssm_camera.core import render_kernels
from ssm_common import jit
from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course

MODEL = CameraModel(CameraParams())

needs_compiled = pytest.mark.skipif(not jit.activate(default=True),
                                    reason='numba absent or SSM_JIT=0: the renderer uses numpy')


def _courses():
    oval = Course()
    return {'oval': oval,
            'oval with gaps': Course(gaps=((0.3, 0.9), (2.0, 2.05), (4.0, 4.4))),
            's_bend file': course_file.load('s_bend'),
            'bay file (open)': course_file.load('bay')}


def _poses(course, rnd: random.Random, n: int):
    """Poses near the tape (the camera sees it), some far off, arm swung both ways."""
    for _ in range(n):
        s = rnd.uniform(0.0, course.lap_length)
        x, y, heading = course.pose_at(s)[:3]
        off = rnd.choice((0.0, rnd.gauss(0.0, 0.03), rnd.uniform(-1.0, 1.0)))
        yield (x - off * math.sin(heading) - 0.075 * math.cos(heading),
               y + off * math.cos(heading) - 0.075 * math.sin(heading),
               heading + rnd.gauss(0.0, 0.2), rnd.uniform(-0.9, 0.9))


@needs_compiled
@pytest.mark.parametrize('name', sorted(_courses()))
def test_fused_frames_are_the_numpy_frames_byte_for_byte(name, monkeypatch):
    course = _courses()[name]
    fused, plain = Renderer(course, MODEL), Renderer(course, MODEL)
    rnd = random.Random(name)
    seen_tape = 0
    for pose in _poses(course, rnd, 300):
        a = fused.render(*pose)
        ov_a = fused.overlap(*pose).copy()
        monkeypatch.setattr(render_kernels, 'use_kernels', lambda: False)
        b = plain.render(*pose)
        ov_b = plain.overlap(*pose).copy()
        monkeypatch.undo()
        assert a.dtype == b.dtype == np.uint8 and a.shape == b.shape
        assert a.tobytes() == b.tobytes(), pose
        assert ov_a.tobytes() == ov_b.tobytes(), pose
        seen_tape += int(a.max() > a.min())
    assert seen_tape > 100          # the comparison was about frames with tape in them


@needs_compiled
def test_the_loops_keep_numpys_rules_for_nan_signed_zero_and_inf():
    vals = np.array([np.nan, -0.0, 0.0, -np.inf, np.inf, -1e-30, 1e-30, 0.25, -0.25, 3.0],
                    np.float32)
    pts = np.zeros((vals.size, 1, 2), np.float32)
    pts[:, 0, 0], pts[:, 0, 1] = vals, vals[::-1]
    half = np.float32(0.35)
    ax, py = np.empty_like(vals), np.empty_like(vals)
    render_kernels.segment_offsets(pts, half, ax, py)
    assert ax.tobytes() == np.maximum(np.abs(vals) - half, 0.0).tobytes()   # signed zeros too
    assert py.tobytes() == vals[::-1].tobytes()
    reach, cap = np.full_like(vals, 0.02), np.full_like(vals, 0.01)
    out = np.empty_like(vals)
    render_kernels.footprint_overlap(vals, reach, cap, out)
    assert out.tobytes() == np.maximum(np.minimum(reach - vals, cap), 0.0).tobytes()
    ov = np.array([0.0, 0.005, 0.01, 0.0099999], np.float32)
    slope = np.array([0.0, 2.0e4, 1.2e4, 1.5e4], np.float32)
    frame = np.empty(ov.size, np.uint8)
    render_kernels.grey_levels(ov, slope, np.float32(40.5), frame)
    assert frame.tobytes() == (ov * slope + np.float32(40.5)).astype(np.uint8).tobytes()


def test_every_buffer_opencv_touches_is_on_one_alignment():
    """OpenCV's vector/scalar split depends on addresses (render_kernels.ALIGN): a renderer made
    after odd-sized allocations must still have all its cv2 buffers on the 64-byte boundary."""
    junk = [np.empty(k, np.uint8) for k in (1, 3, 17, 100, 1000)]
    for course in (Course(), course_file.load('s_bend')):
        r = Renderer(course, MODEL)
        buffers = [r._body, r._pts, r._tmp, r._py_flat, r._dist, r._overlap]
        if r.field is not None:
            buffers.append(r.field.dist)
        assert render_kernels.ALIGN == 64
        assert all(b.ctypes.data % 64 == 0 for b in buffers)
        assert all(b.flags.c_contiguous for b in buffers)
    for shape in (5, (7, 1, 2), (3, 33)):
        a = render_kernels.aligned_zeros(shape, np.float32)
        assert a.shape == (shape if isinstance(shape, tuple) else (shape,))
        assert a.ctypes.data % 64 == 0 and not a.any()
    del junk


def test_two_renderers_give_the_same_distances_bit_for_bit():
    """The symptom ALIGN cures: 1 ulp between two renderers' distances for the same pose."""
    a, b = Renderer(Course(), MODEL), Renderer(Course(), MODEL)
    rnd = random.Random('alignment')
    for pose in _poses(Course(), rnd, 200):
        assert a.overlap(*pose).tobytes() == b.overlap(*pose).tobytes(), pose
        assert a._dist.tobytes() == b._dist.tobytes()
