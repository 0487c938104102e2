"""The detector's compiled stripe pass (core.stripe_kernel) gives the numpy path's detections,
field for field and bit for bit."""
from __future__ import annotations

import dataclasses
import math
import random

import numpy as np
import pytest

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_common import jit
from ssm_common.params import replace_flat
from ssm_controller.core import stripe_kernel
from ssm_controller.core.detect import TapeDetector
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.params import ControllerParams
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course

pytestmark = pytest.mark.skipif(not jit.activate(default=True),
                                reason='numba absent or SSM_JIT=0: the detector uses numpy')

DETECTORS = {
    'defaults (otsu, parabola)': {},
    'fixed threshold, line': {'detect.threshold_mode': 'fixed', 'detect.fixed_threshold': 90,
                              'detect.fit_order': 1},
    'narrow stripes, big margin': {'detect.min_stripe_px': 4, 'detect.max_stripe_px': 12,
                                   'detect.noise_margin': 6.0, 'detect.band_half_rows': 8},
}


def _frames(seed: str, n: int):
    """Rendered frames (oval and a file course, clean and noisy) and random bands."""
    rnd = random.Random(seed)
    noisy = replace_flat(CameraParams(), {'noise_sigma': 6.0, 'blur_sigma': 0.8, 'gain': 1.2})
    for course in (Course(), course_file.load('s_bend')):
        for params in (CameraParams(), noisy):
            model = CameraModel(params)
            r = Renderer(course, model)
            for k in range(n):
                x, y, h = course.pose_at(rnd.uniform(0.0, course.lap_length))[:3]
                off = rnd.choice((0.0, rnd.gauss(0.0, 0.02), rnd.uniform(-0.15, 0.15)))
                lf = model.arm_offset
                yield r.render(x - off * math.sin(h) - lf * math.cos(h),
                               y + off * math.cos(h) - lf * math.sin(h),
                               h + rnd.gauss(0.0, 0.15), rnd.uniform(-0.5, 0.5), stamp_ns=k)
    nprnd = np.random.default_rng(7)
    for _ in range(n):
        frame = nprnd.integers(0, 60, (128, 128), dtype=np.uint8)
        col = int(nprnd.integers(0, 128))
        frame[:, max(0, col - 3):col + 3] = nprnd.integers(150, 256)
        yield frame


@pytest.mark.parametrize('variant', sorted(DETECTORS))
def test_compiled_stripes_give_the_numpy_detections_bit_for_bit(variant, monkeypatch):
    params = replace_flat(ControllerParams(), DETECTORS[variant])
    intr = Intrinsics(150.0, 63.5, 63.5, 128, 128)
    compiled, plain = TapeDetector(params, intr), TapeDetector(params, intr)
    found = 0
    for i, frame in enumerate(_frames(variant, 150)):
        a = compiled.detect(frame)
        monkeypatch.setattr(stripe_kernel, 'use_kernel', lambda: False)
        b = plain.detect(frame)
        monkeypatch.undo()
        assert list(map(repr, dataclasses.astuple(a))) == list(map(repr, dataclasses.astuple(b))), i
        found += a.found
    assert found > 200          # most frames had a tape to measure, the rest tested refusals


def test_the_pass_counts_stripe_rows_and_border_cuts_like_numpy():
    band = np.zeros((5, 16), np.uint8)
    band[0, 3:6] = 200            # 3 bright: a stripe
    band[1, 0:2] = 220            # 2 bright, touching the left border: a cut stripe
    band[2, :] = 250              # 16 bright: too wide
    band[3, 15] = 240             # 1 bright: too narrow
    band[4, 10:14] = 90           # 4 bright
    mask = np.where(band > 50, 255, 0).astype(np.uint8)
    vpow = np.stack([np.arange(5, dtype=float) - 2.0] * 5, axis=1) ** np.arange(5)
    n, cut, *moments = stripe_kernel.stripe_moments(band, mask, 10, 2, 8, vpow)
    assert (n, cut) == (3, 1)
    s0 = {0: 3 * 190, 1: 2 * 210, 4: 4 * 80}
    s1 = {0: 190 * (3 + 4 + 5), 1: 210 * (0 + 1), 4: 80 * (10 + 11 + 12 + 13)}
    want_m = [sum(s0[i] * (i - 2.0) ** k for i in s0) for k in range(5)]
    want_r = [sum(s1[i] * (i - 2.0) ** k for i in s1) for k in range(3)]
    assert moments == want_m + want_r
