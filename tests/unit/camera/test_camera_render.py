"""Renderer: stripe position and width, arm rotation, gaps, horizon, effects, determinism."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.errors import InvalidPoseError
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core.course import Course

P = CameraParams()
H, L, F = P.camera_height, P.look_ahead, P.focal_px
D = math.hypot(H, L)
C = 63.5
BG, FG = P.background_level, P.tape_level
# CG on the bottom straight (y = -0.5), heading along it: camera centred on the tape
ON_STRAIGHT = (-0.35, -0.5, 0.0)


def cover(img: np.ndarray) -> np.ndarray:
    """Fraction of tape in each pixel, from the grey levels [0..1]."""
    return (img.astype(float) - BG) / (FG - BG)


def centroid(row: np.ndarray) -> float:
    c = cover(row)
    return float((c * np.arange(row.size)).sum() / c.sum())


def centre_row_stats(img: np.ndarray) -> tuple[float, float]:
    """Stripe centre column and width [px] on the centre row v = 63.5 (rows 63 and 64)."""
    u = 0.5 * (centroid(img[63]) + centroid(img[64]))
    w = 0.5 * (cover(img[63]).sum() + cover(img[64]).sum())
    return u, w


def test_centred_on_the_straight_a_vertical_stripe_at_the_centre_column():
    r = Renderer(Course(), CameraModel(P))
    img = r.render(*ON_STRAIGHT, 0.0)
    assert img.shape == (128, 128) and img.dtype == np.uint8
    u, w = centre_row_stats(img)
    assert u == pytest.approx(C, abs=0.02)
    assert w == pytest.approx(F * 0.02 / D, abs=0.05)  # 11.76 px
    # vertical: every row that sees the straight has its stripe centred on column 63.5
    rays = CameraModel(P).ground_rays
    pan_x = ON_STRAIGHT[0] + P.vehicle.l_f
    on_straight = pan_x + rays.x[:, 64] < Course().right_centre_x - 0.01
    rows = np.flatnonzero(on_straight & (cover(img).sum(axis=1) > 0.5))
    assert rows.size >= 90
    assert max(abs(centroid(img[i]) - C) for i in rows) < 0.05
    # each such row shows the tape as wide as its footprint predicts (tape / footprint width)
    for i in (rows[2], 50, 100, 127):
        assert cover(img[i]).sum() == pytest.approx(0.02 / rays.footprint_width[i, 64], rel=0.01)


@pytest.mark.parametrize('arm', [0.05, -0.1, 0.2, -0.35])
def test_turning_the_arm_moves_the_stripe_by_the_predicted_amount(arm):
    r = Renderer(Course(), CameraModel(P))
    img = r.render(*ON_STRAIGHT, arm)
    u, w = centre_row_stats(img)
    # the centre row sees the floor line L along the arm; it crosses the tape (the arm's
    # origin lies on it) L tan(arm) to the right of the arm, i.e. f L tan(arm) / D px
    shift = F * L * math.tan(arm) / D
    assert u - C == pytest.approx(shift, abs=0.1)
    # the tape crosses the row at angle arm: it covers tape_width / cos(arm) of the line
    assert w == pytest.approx(F * 0.02 / math.cos(arm) / D, rel=0.02)


def test_lateral_offset_of_the_car_moves_the_stripe():
    r = Renderer(Course(), CameraModel(P))
    x, y, th = ON_STRAIGHT
    img = r.render(x, y + 0.015, th, 0.0)   # car 1.5 cm left of the tape: tape on the right
    u, _ = centre_row_stats(img)
    assert u - C == pytest.approx(F * 0.015 / D, abs=0.05)


def test_renderer_distance_matches_course_signed_distance():
    course = Course()
    model = CameraModel(P)
    r = Renderer(course, model)
    px, py, heading = course.pose_at(1.2)      # front axle on the tape in the right curve
    pose_t = (px - P.vehicle.l_f * math.cos(heading), py - P.vehicle.l_f * math.sin(heading), heading,
              math.asin(L / (2 * course.radius)))
    img = r.render(*pose_t)
    rays = model.ground_rays
    pose = model.pose_from(*pose_t)
    c, s = math.cos(pose.heading), math.sin(pose.heading)
    bx, by = rays.x.astype(float), rays.y.astype(float)
    gx, gy = pose.pan_x + c * bx - s * by, pose.pan_y + s * bx + c * by
    d = np.abs(course.signed_distance(gx, gy))
    w = rays.footprint_width.astype(float)
    overlap = np.clip(np.minimum(d + w / 2, 0.01) - np.maximum(d - w / 2, -0.01), 0.0, None)
    want = BG + (FG - BG) * overlap / w
    assert np.max(np.abs(img - want)) <= 0.51
    assert (img > BG).sum() > 500


def test_gaps_render_no_tape():
    plain = Course()
    gap = (0.45, 0.6)                          # on the bottom straight, ahead of the car
    gapped = dataclasses.replace(plain, gaps=(gap,))
    model = CameraModel(P)
    a = Renderer(plain, model).render(*ON_STRAIGHT, 0.0)
    b = Renderer(gapped, model).render(*ON_STRAIGHT, 0.0)
    rays = model.ground_rays
    s = plain.progress(ON_STRAIGHT[0] + P.vehicle.l_f + rays.x.astype(float),
                       ON_STRAIGHT[1] + rays.y.astype(float))
    inside = (s >= gap[0]) & (s < gap[1])
    assert (a[inside] > BG).sum() > 100        # tape was there ...
    assert np.all(b[inside] == BG)             # ... and the gap hides it
    assert np.array_equal(a[~inside], b[~inside])


def test_whole_visible_tape_covered_gives_an_empty_frame():
    course = Course(gaps=((0.0, 2.0), (4.0, Course().lap_length)))
    img = Renderer(course, CameraModel(P)).render(-0.45, -0.5, 0.0, 0.0)
    assert np.all(img == BG)


def test_rows_above_the_horizon_show_the_floor_level():
    wide = CameraParams(camera_height=0.03, look_ahead=0.5, focal_px=60.0)
    model = CameraModel(wide)
    img = Renderer(Course(), model).render(*ON_STRAIGHT, 0.0)
    sky = ~model.ground_rays.valid
    assert sky.any() and np.all(img[sky] == BG)
    assert (img[~sky] > BG).any()


def test_same_inputs_give_identical_bytes_and_no_hidden_state():
    model = CameraModel(P)
    r1, r2 = Renderer(Course(), model), Renderer(Course(), CameraModel(P))
    a = r1.render(0.1, -0.45, 0.3, -0.1)
    other = r1.render(-0.8, 0.3, 2.0, 0.2)
    assert not np.array_equal(a, other)
    assert r1.render(0.1, -0.45, 0.3, -0.1).tobytes() == a.tobytes()
    assert r2.render(0.1, -0.45, 0.3, -0.1).tobytes() == a.tobytes()
    assert r1.render(0.1, -0.45, 0.3, -0.1, stamp_ns=5_000_000).tobytes() == a.tobytes()


def test_sensor_noise_is_seeded_per_stamp():
    noisy = CameraParams(noise_sigma=4.0, seed=7)
    r = Renderer(Course(), CameraModel(noisy))
    a = r.render(*ON_STRAIGHT, 0.0, stamp_ns=3_000_000)
    b = Renderer(Course(), CameraModel(noisy)).render(*ON_STRAIGHT, 0.0, stamp_ns=3_000_000)
    c = r.render(*ON_STRAIGHT, 0.0, stamp_ns=4_000_000)
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()
    clean = Renderer(Course(), CameraModel(P)).render(*ON_STRAIGHT, 0.0)
    floor = clean == BG
    assert np.std(a[floor].astype(float) - BG) == pytest.approx(4.0, rel=0.1)
    with pytest.raises(InvalidPoseError):
        r.render(*ON_STRAIGHT, 0.0, stamp_ns=-1)


def test_gain_and_blur():
    clean = Renderer(Course(), CameraModel(P)).render(*ON_STRAIGHT, 0.0)
    bright = Renderer(Course(), CameraModel(CameraParams(gain=2.0))).render(*ON_STRAIGHT, 0.0)
    assert np.all(bright[clean == BG] == 2 * BG) and np.all(bright[clean == FG] == 255)
    blurred = Renderer(Course(), CameraModel(CameraParams(blur_sigma=1.5))).render(*ON_STRAIGHT, 0.0)
    assert blurred[63].sum() == pytest.approx(clean[63].sum(), rel=0.01)   # energy kept
    assert np.count_nonzero(blurred[63] > BG) > np.count_nonzero(clean[63] > BG) + 4
    assert centroid(blurred[63]) == pytest.approx(centroid(clean[63]), abs=0.05)


def test_non_finite_pose_is_refused():
    r = Renderer(Course(), CameraModel(P))
    with pytest.raises(InvalidPoseError):
        r.render(0.0, 0.0, float('nan'), 0.0)


def test_gaps_match_a_per_pixel_progress_test_around_the_lap():
    gaps = ((0.3, 0.42), (1.9, 2.6), (4.4, 4.5))
    plain, gapped = Course(), Course(gaps=gaps)
    model = CameraModel(P)
    r_plain, r_gap = Renderer(plain, model), Renderer(gapped, model)
    rays = model.ground_rays
    hidden_any = False
    for s in np.linspace(0.0, plain.lap_length, 24, endpoint=False):
        x, y, h = plain.pose_at(s)
        pose_t = (x - P.vehicle.l_f * math.cos(h), y - P.vehicle.l_f * math.sin(h), h, 0.15)
        a, b = r_plain.render(*pose_t), r_gap.render(*pose_t)
        pose = model.pose_from(*pose_t)
        c, sn = math.cos(pose.heading), math.sin(pose.heading)
        bx, by = rays.x.astype(float), rays.y.astype(float)
        prog = plain.progress(pose.pan_x + c * bx - sn * by, pose.pan_y + sn * bx + c * by)
        inside = gapped.in_gap(prog)
        want = np.where(inside, BG, a)
        assert np.array_equal(b, want), s
        hidden_any |= bool((a[inside] > BG).any())
    assert hidden_any


@pytest.mark.parametrize('pose', [(1e300, -1e300, 0.3, 0.1), (-1.7e308, 0.0, 0.0, 0.0),
                                  (3e38, 3e38, 1.0, 0.0), (40.0, 0.0, 0.0, 0.0)])
def test_a_pose_far_from_the_course_shows_only_the_floor(pose, recwarn):
    # absurd but finite poses once overflowed float32 to NaN and cast it to uint8
    img = Renderer(Course(), CameraModel(P)).render(*pose)
    assert np.all(img == BG)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_skipping_the_far_poses_changes_no_frame():
    # the short cut for poses from which no pixel can reach the tape gives the same bytes as
    # the full computation, for poses on, near and just beyond its threshold
    rng = np.random.default_rng(11)
    fast = Renderer(Course(), CameraModel(P))
    full = Renderer(Course(), CameraModel(P))
    full._tape_reach = math.inf  # noqa: SLF001 (the full computation for every pose)
    culled = 0
    for _ in range(400):
        pose = (rng.uniform(-2.5, 2.5), rng.uniform(-2.0, 2.0), rng.uniform(-math.pi, math.pi),
                rng.uniform(-0.4, 0.4))
        a, b = fast.render(*pose), full.render(*pose)
        assert a.tobytes() == b.tobytes(), pose
        x, y, theta, _ = pose
        lf = fast.model.arm_offset
        culled += abs(fast.course.signed_distance(x + lf * math.cos(theta),
                                                  y + lf * math.sin(theta))) > fast._tape_reach
    assert 20 < culled < 380, culled  # both sides of the threshold were exercised
