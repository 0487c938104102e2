"""TapeDetector on rendered and synthetic frames: offset, angle, bearing, no-tape, bad input."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controller_truth import centre_row_truth
from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_controller.core.detect import TapeDetector
from ssm_controller.core.errors import (ControllerError, EmptyImageError, ImageDtypeError, ImageError,
                                        ImageShapeError, IntrinsicsError)
from ssm_controller.core.geometry import Intrinsics, bearing_from_offset
from ssm_controller.core.params import ControllerParams, DetectParams
from ssm_controller.core.synthetic import blank_frame, stripe_frame
from ssm_vehicle_sim.core.course import Course

COURSE = Course()
MODEL = CameraModel(CameraParams())
RENDER = Renderer(COURSE, MODEL)
LF = MODEL.arm_offset


def car_pose(s: float, lateral: float = 0.0, dtheta: float = 0.0, arm: float = 0.0):
    """CG pose with the front axle ``lateral`` [m] left of centreline point s, heading + dtheta."""
    x, y, h = COURSE.pose_at(s)
    x, y = x - lateral * math.sin(h), y + lateral * math.cos(h)
    th = h + dtheta
    return (x - LF * math.cos(th), y - LF * math.sin(th), th, arm)


CASES = [car_pose(0.2), car_pose(0.3, 0.01), car_pose(0.35, -0.02, 0.05), car_pose(0.1, 0.0, 0.0, 0.2),
         car_pose(0.4, 0.005, -0.1, -0.15), car_pose(1.0, 0.0, 0.0, 0.227), car_pose(1.4, 0.01, 0.1, 0.1),
         car_pose(1.8, -0.01, 0.0, 0.3), car_pose(0.6, 0.0, 0.0, 0.1), car_pose(2.4, 0.02, 0.0, 0.2),
         car_pose(3.9, 0.0, -0.2, 0.4), car_pose(0.05, 0.03, 0.0, -0.3)]


@pytest.mark.parametrize('pose_t', CASES)
def test_offset_on_rendered_frames_within_half_a_pixel(pose_t):
    truth = centre_row_truth(COURSE, MODEL, pose_t)
    assert truth is not None and abs(truth[0]) < 50.0
    det = TapeDetector(ControllerParams()).detect(RENDER.render(*pose_t))
    assert det.found
    assert abs(det.offset_px - truth[0]) < 0.5
    assert det.quality > 0.9
    # bearing: the floor angle of that point seen from the pan axis
    assert det.bearing == pytest.approx(truth[1], abs=2e-3)


def test_rendered_offsets_are_sub_pixel_on_the_straight():
    det = TapeDetector(ControllerParams())
    worst = 0.0
    for lateral in np.linspace(-0.03, 0.03, 13):
        for arm in (-0.2, 0.0, 0.1):
            pose_t = car_pose(0.3, lateral, 0.0, arm)
            truth = centre_row_truth(COURSE, MODEL, pose_t)
            d = det.detect(RENDER.render(*pose_t))
            worst = max(worst, abs(d.offset_px - truth[0]))
    assert worst < 0.05


@pytest.mark.parametrize('u0, angle', [(63.5, 0.0), (70.25, 0.0), (40.8, 0.2), (90.1, -0.3),
                                       (55.55, 0.45)])
def test_synthetic_stripes_offset_and_angle(u0, angle):
    det = TapeDetector(ControllerParams()).detect(stripe_frame(u0, angle=angle))
    assert det.found
    assert det.offset_px == pytest.approx(u0 - 63.5, abs=0.05)
    assert det.angle == pytest.approx(angle, abs=0.01)


def test_angle_sign_far_end_leaning_left_is_positive():
    d = TapeDetector(ControllerParams())
    img = stripe_frame(63.5, angle=0.3)
    assert img[40].argmax() < img[90].argmax()       # upper (far) rows further left
    assert d.detect(img).angle > 0.0


def test_noisy_blurred_rendered_frame():
    cam = CameraParams(noise_sigma=4.0, blur_sigma=0.8, gain=0.8, seed=3)
    r = Renderer(COURSE, CameraModel(cam))
    det = TapeDetector(ControllerParams())
    for k, pose_t in enumerate(CASES[:6]):
        truth = centre_row_truth(COURSE, MODEL, pose_t)
        d = det.detect(r.render(*pose_t, stamp_ns=k * 1_000_000))
        assert d.found and abs(d.offset_px - truth[0]) < 0.5


def test_fixed_threshold_and_line_fit_modes():
    p = ControllerParams(detect=DetectParams(threshold_mode='fixed', fit_order=1))
    d = TapeDetector(p).detect(stripe_frame(71.3, angle=-0.1))
    assert d.found and d.offset_px == pytest.approx(7.8, abs=0.05)
    assert d.threshold == 125.0


@pytest.mark.parametrize('img', [
    blank_frame(20.0),
    blank_frame(20.0, noise_sigma=4.0, seed=1),
    blank_frame(240.0),                                       # all white: no stripe
    stripe_frame(63.5, rows=(0, 30)),                         # tape only far away, outside the band
    stripe_frame(63.5, tape=45.0, noise_sigma=2.0),           # too little contrast
    stripe_frame(63.5, width_px=90.0),                        # far too wide to be the tape
], ids=['black', 'noise', 'white', 'outside-band', 'low-contrast', 'too-wide'])
def test_frames_without_tape_are_not_found_and_never_offset_zero(img):
    d = TapeDetector(ControllerParams()).detect(img)
    assert not d.found
    assert math.isnan(d.offset_px) and math.isnan(d.bearing)
    assert d.quality == 0.0


def test_rendered_gap_frame_is_lost():
    gapped = Renderer(dataclasses.replace(COURSE, gaps=((0.0, 2.0), (4.0, COURSE.lap_length))), MODEL)
    d = TapeDetector(ControllerParams()).detect(gapped.render(*car_pose(0.2)))
    assert not d.found and math.isnan(d.offset_px)


def test_stripe_cut_by_the_border_lowers_quality():
    d = TapeDetector(ControllerParams()).detect(stripe_frame(2.0, width_px=10.0))
    assert d.found and d.quality < 0.5


@pytest.mark.parametrize('img, error', [
    (np.zeros((0, 128), np.uint8), EmptyImageError),
    ([[0] * 128] * 128, EmptyImageError),
    (np.zeros((64, 64), np.uint8), ImageShapeError),
    (np.zeros((128, 128, 3), np.uint8), ImageShapeError),
    (np.zeros((128, 128), np.float32), ImageDtypeError),
    (np.zeros((128, 128), np.uint16), ImageDtypeError),
])
def test_bad_frames_raise_specific_errors(img, error):
    with pytest.raises(error) as info:
        TapeDetector(ControllerParams()).detect(img)
    assert isinstance(info.value, ImageError) and isinstance(info.value, ControllerError)


def test_camera_info_intrinsics_replace_the_fallback():
    det = TapeDetector(ControllerParams())
    det.set_intrinsics(Intrinsics.from_k([80.0, 0, 31.5, 0, 80.0, 31.5, 0, 0, 1], 64, 64))
    d = det.detect(stripe_frame(40.0, size=(64, 64), v_ref=31.5, width_px=6.0))
    assert d.found and d.offset_px == pytest.approx(8.5, abs=0.05)
    assert d.bearing == pytest.approx(bearing_from_offset(8.5, 80.0, 0.12, 0.225), abs=1e-3)
    with pytest.raises(ImageShapeError):
        det.detect(np.zeros((128, 128), np.uint8))
    with pytest.raises(IntrinsicsError):
        Intrinsics.from_k([0.0, 0, 31.5, 0, 80.0, 31.5, 0, 0, 1], 64, 64)
    with pytest.raises(IntrinsicsError):
        Intrinsics.from_k([80.0, 0, 31.5], 64, 64)


def test_bearing_geometry():
    h, l = 0.12, 0.225
    dd = math.hypot(h, l)
    assert bearing_from_offset(0.0, 150.0, h, l) == 0.0
    # tape 10 px left of centre: x = -10 / f, floor offset x * D to the left, bearing > 0 (CCW)
    assert bearing_from_offset(-10.0, 150.0, h, l) == pytest.approx(math.atan(10 / 150 * dd / l))
    assert bearing_from_offset(10.0, 150.0, h, l) == pytest.approx(-math.atan(10 / 150 * dd / l))
