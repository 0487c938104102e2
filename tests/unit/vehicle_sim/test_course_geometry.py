"""Course against the analytic geometry of NOTES.md (Geometry), not against itself.

The oval: bottom straight on y = -0.5 m from A = (-0.5, -0.5) m to (0.2, -0.5) m, semicircle
centres (-0.5, 0) m and (0.2, 0) m, radius 0.5 m, driven counter-clockwise. Every expected
value below is written from that description by hand (numbers, not calls into Course), so a
wrong constant or formula in Course fails here even where the renderer, the detection
truth, the synthetic bags and the metrics (which all take Course as their reference) would
agree with it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_vehicle_sim.core.course import Course, LapCounter
from ssm_vehicle_sim.core.errors import CourseError

C = Course()
PI = math.pi
LAP = 2 * 0.7 + 2 * PI * 0.5          # 4.541592653589793 m (NOTES.md: 4.5416 m)


def test_lap_length_and_centres_are_the_papers():
    assert C.lap_length == pytest.approx(4.5416, abs=5e-5)
    assert C.lap_length == pytest.approx(LAP, abs=1e-12)
    assert (C.left_centre_x, C.right_centre_x, C.centre_y) == pytest.approx((-0.5, 0.2, 0.0), abs=1e-12)
    # right curve, top straight, left curve, lap end begin at 0.7, 0.7 + pi/2, 1.4 + pi/2, LAP
    assert C.segment_bounds() == pytest.approx((0.7, 0.7 + PI / 2, 1.4 + PI / 2, LAP), abs=1e-12)


# (s [m], x [m], y [m], heading [rad]) written from the description: quarter and half points
POSES = [
    (0.0, -0.5, -0.5, 0.0),                                  # A
    (0.35, -0.15, -0.5, 0.0),                                # middle of the bottom straight
    (0.7, 0.2, -0.5, 0.0),                                   # start of the right curve
    (0.7 + PI / 4, 0.2 + 0.5, 0.0, PI / 2),                  # rightmost point
    (0.7 + PI / 8, 0.2 + 0.5 * math.sin(PI / 4), -0.5 * math.cos(PI / 4), PI / 4),
    (0.7 + PI / 2, 0.2, 0.5, PI),                            # top straight starts
    (1.05 + PI / 2, -0.15, 0.5, PI),
    (1.4 + PI / 2, -0.5, 0.5, PI),                           # left curve starts
    (1.4 + 3 * PI / 4, -1.0, 0.0, 3 * PI / 2),               # leftmost point
    (LAP - 1e-9, -0.5, -0.5, 2 * PI),                        # just before A again
]


@pytest.mark.parametrize('s,x,y,h', POSES)
def test_pose_at_known_points(s, x, y, h):
    px, py, ph = C.pose_at(s)
    assert (px, py) == pytest.approx((x, y), abs=1e-8)
    assert math.cos(ph - h) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize('s,x,y,h', POSES[:-1])
def test_progress_inverts_pose_at_at_known_points(s, x, y, h):
    assert C.progress(x, y) == pytest.approx(s, abs=1e-9)
    # points off the line, 3 cm along the outward normal (right of the direction of travel)
    nx, ny = math.sin(h), -math.cos(h)
    assert C.progress(x + 0.03 * nx, y + 0.03 * ny) == pytest.approx(s, abs=1e-9)


def test_pose_at_wraps_whole_laps():
    for s in (0.3, 2.0, 4.0):
        assert C.pose_at(s + 3 * LAP) == pytest.approx(C.pose_at(s), abs=1e-9)
        assert C.pose_at(s - LAP) == pytest.approx(C.pose_at(s), abs=1e-9)


@pytest.mark.parametrize('x,y,d', [
    (-0.15, -0.5, 0.0),          # on the bottom straight
    (-0.15, -0.53, 0.03),        # 3 cm below it: outside the loop, positive
    (-0.15, -0.47, -0.03),       # 3 cm above it: inside, negative
    (0.0, 0.0, -0.5),            # the middle of the oval: half the width inside
    (-0.15, 0.62, 0.12),         # above the top straight
    (0.2 + 0.6, 0.0, 0.1),       # right of the right curve, on the centre's height
    (0.2 + 0.3 * math.cos(1.0), 0.3 * math.sin(1.0), -0.2),   # inside the right curve
    (-0.5 - 0.4 * math.cos(0.3), -0.4 * math.sin(0.3), -0.1),  # inside the left curve
    (-0.5 - 3.0, 4.0, 4.5),      # far away: 5 m from the left centre, minus R
])
def test_signed_distance_sign_and_value_at_known_points(x, y, d):
    assert C.signed_distance(x, y) == pytest.approx(d, abs=1e-12)
    assert float(C.signed_distance(np.array([x]), np.array([y]))[0]) == pytest.approx(d, abs=1e-12)


def test_signed_distance_of_points_along_the_normal_is_the_offset():
    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, LAP, 500)
    off = rng.uniform(-0.3, 0.3, 500)
    pts = np.array([C.pose_at(v) for v in s])
    x = pts[:, 0] + off * np.sin(pts[:, 2])
    y = pts[:, 1] - off * np.cos(pts[:, 2])
    np.testing.assert_allclose(C.signed_distance(x, y), off, atol=1e-12)


@pytest.mark.parametrize('s,kind,idx', [
    (0.0, 'straight', 0), (0.6999, 'straight', 0), (0.7, 'curve', 0), (0.7 + PI / 2 - 1e-6, 'curve', 0),
    (0.7 + PI / 2 + 1e-6, 'straight', 1), (1.4 + PI / 2 - 1e-6, 'straight', 1),
    (1.4 + PI / 2 + 1e-6, 'curve', 1), (LAP - 1e-6, 'curve', 1), (LAP + 0.1, 'straight', 0),
])
def test_segment_boundaries(s, kind, idx):
    assert C.segment_at(s) == (kind, idx)
    assert C.curvature_at(s) == (2.0 if kind == 'curve' else 0.0)   # 1 / 0.5 m


def test_a_shifted_course_moves_everything_with_it():
    c = Course(straight_length=1.3, radius=0.7, start_x=0.2, start_y=-1.0)
    assert c.lap_length == pytest.approx(2.6 + 1.4 * PI, abs=1e-12)
    assert c.pose_at(1.3 + 0.35 * PI)[:2] == pytest.approx((1.5 + 0.7, -0.3), abs=1e-9)
    assert c.signed_distance(0.85, -0.3) == pytest.approx(-0.7, abs=1e-12)


def test_lap_counter_counts_forward_laps_only():
    lc = LapCounter(C)
    s = np.arange(0.0, 3 * LAP + 0.5, 0.01) % LAP        # 3 laps and a bit, 1 cm steps
    for v in s:
        lc.update(float(v))
    assert lc.laps == 3
    assert lc.distance == pytest.approx(len(s) * 0.01 - 0.01, abs=1e-6)
    back = LapCounter(C)                                  # reversing across A: no lap
    for v in np.arange(1.0, -2.0, -0.01) % LAP:
        back.update(float(v))
    assert back.laps == 0 and back.distance == pytest.approx(-2.99, abs=1e-6)
    wobble = LapCounter(C)                                # to and fro over A: still no lap
    for v in [LAP - 0.01, 0.01, LAP - 0.01, 0.01, LAP - 0.01]:
        wobble.update(v)
    assert wobble.laps == 0


def test_the_nodes_build_the_papers_course_from_their_default_parameters():
    """The plant's and the camera's course (built from their parameters and YAML defaults,
    not Course()'s own defaults) is the oval of NOTES.md."""
    from ssm_camera.core.params import CameraParams
    from ssm_vehicle_sim.core.params import VehicleSimParams
    for built in (VehicleSimParams().course.build(), CameraParams().course.build()):
        assert built.lap_length == pytest.approx(LAP, abs=1e-12)
        assert (built.left_centre_x, built.right_centre_x, built.centre_y, built.radius) == \
            pytest.approx((-0.5, 0.2, 0.0, 0.5), abs=1e-12)
        assert built.pose_at(0.0) == pytest.approx((-0.5, -0.5, 0.0), abs=1e-12)
        assert built.signed_distance(0.0, 0.0) == pytest.approx(-0.5, abs=1e-12)


def test_bad_geometry_is_refused():
    with pytest.raises(CourseError, match='radius > 0'):
        Course(radius=0.0)
    with pytest.raises(CourseError, match='lap length 4.5416'):
        Course(gaps=((1.0, 5.0),))
