"""Course.progress: the scalar path for two floats gives the array path's bits."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_vehicle_sim.core.course import Course

COURSES = [Course(), Course(straight_length=0.0),
           Course(straight_length=1.3, radius=0.7, start_x=0.2, start_y=-1.0)]


@pytest.mark.parametrize('course', COURSES, ids=['default', 'circle', 'shifted'])
def test_scalar_progress_equals_the_array_path(course):
    rng = np.random.default_rng(7)
    n = 20000
    xs = np.concatenate([rng.uniform(-2.5, 2.5, n),
                         rng.choice([course.left_centre_x, course.right_centre_x, 0.0, -0.0], 2000),
                         rng.normal(course.right_centre_x, 1e-12, 2000)])
    ys = np.concatenate([rng.uniform(-2.5, 2.5, n), rng.choice([course.centre_y, -0.0], 2000),
                         rng.uniform(-2.5, 2.5, 2000)])
    want = course.progress(xs, ys)                                 # numpy, vectorised
    got = np.array([course.progress(x, y) for x, y in zip(xs.tolist(), ys.tolist())])
    assert got.tobytes() == want.tobytes()
    assert all(type(course.progress(x, y)) is float for x, y in zip(xs[:10].tolist(), ys[:10].tolist()))


def test_non_finite_points_keep_the_array_semantics():
    c = Course()
    for x, y in ((math.nan, 0.0), (0.0, math.inf), (-math.inf, -0.5)):
        want = c.progress(np.float64(x), np.float64(y))
        assert repr(c.progress(x, y)) == repr(want)


def test_signed_distance_scalar_path_matches_the_array_path_bit_for_bit():
    course = Course()
    rng = np.random.default_rng(4)
    pts = rng.uniform([-2.0, -1.5], [2.0, 1.5], size=(2000, 2))
    pts[:3] = [[course.left_centre_x, 0.3], [course.right_centre_x, -0.2], [1e300, -1e300]]
    array = course.signed_distance(pts[:, 0], pts[:, 1])
    for (x, y), d in zip(pts.tolist(), array.tolist()):
        assert course.signed_distance(x, y) == d, (x, y)
