"""The emulator's plain-float kinematics and interpolation equal the array functions bit for bit."""
from __future__ import annotations

import math
import random

import numpy as np

from ssm_mocap.core.emulator import _flat_hermite, _flat_kinematics, hermite, marker_kinematics


def test_flat_kinematics_and_hermite_equal_the_array_functions():
    rnd = random.Random('mocap-flat')
    for _ in range(2000):
        offsets = np.array([[rnd.uniform(0.0, 0.3), rnd.uniform(-0.01, 0.01), rnd.uniform(-0.1, 0.2)],
                            [-rnd.uniform(0.0, 0.3), rnd.choice((0.0, -0.0, 0.01)), 0.05]])
        rows = tuple(tuple(map(float, r)) for r in offsets)
        states = [(rnd.uniform(-2, 2), rnd.uniform(-2, 2), rnd.uniform(-20, 20), rnd.gauss(0, 2),
                   rnd.gauss(0, 2), rnd.choice((0.0, rnd.gauss(0, 5)))) for _ in range(2)]
        (p0, v0), (p1, v1) = (marker_kinematics(offsets, *s) for s in states)
        (fp0, fv0), (fp1, fv1) = (_flat_kinematics(rows, *s) for s in states)
        assert np.array(fp0).reshape(2, 3).tobytes() == p0.tobytes()
        assert np.array(fv1).reshape(2, 3).tobytes() == v1.tobytes()
        h = rnd.choice((1e-3, 2e-3, 0.25e-3))
        for s in (0.0, 1.0, rnd.random(), 1.0 / 3.0):
            want = hermite(p0, v0, p1, v1, h, s)
            got = np.array(_flat_hermite(fp0, fv0, fp1, fv1, h, s)).reshape(2, 3)
            assert got.tobytes() == want.tobytes(), (s, h)
        assert all(math.isfinite(v) for v in fp1)
