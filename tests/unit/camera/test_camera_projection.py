"""CameraModel: pose, projection (checked against hand geometry) and precomputed floor rays."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.errors import CameraError, InvalidPointsError, InvalidPoseError
from ssm_camera.core.params import CameraParams

P = CameraParams()
H, L, F, LF = P.camera_height, P.look_ahead, P.focal_px, P.vehicle.l_f
C = 63.5
POSES = [(-0.3, -0.5, 0.0, 0.0), (0.4, 0.1, 1.2, -0.3), (-1.0, 0.2, -2.5, 0.45), (0.0, 0.0, math.pi, 0.0)]


def world_point(pose, forward: float, left: float) -> np.ndarray:
    """Floor point ``forward`` along the arm and ``left`` of it, from the pan axis [m]."""
    x, y, th, arm = pose
    px, py = x + LF * math.cos(th), y + LF * math.sin(th)
    psi = th + arm
    return np.array([px + forward * math.cos(psi) - left * math.sin(psi),
                     py + forward * math.sin(psi) + left * math.cos(psi), 0.0])


def hand_pixel(forward: float, left: float) -> tuple[float, float]:
    """Pixel of a floor point by angles only: depression angle and depth along the axis.

    The point is seen ``atan(H / forward)`` below the horizontal, i.e. ``that - tilt`` below
    the optical axis (row offset f tan of it); its depth along the axis is its distance in
    the vertical plane of the arm times the cosine of that angle; it appears ``left / depth``
    focal lengths left of the centre.
    """
    tilt = math.atan(H / L)
    below = math.atan2(H, forward) - tilt
    depth = math.hypot(forward, H) * math.cos(below)
    return C - F * left / depth, C + F * math.tan(below)


@pytest.mark.parametrize('pose', POSES)
def test_sensor_point_at_arm_length_lands_on_the_image_centre(pose):
    m = CameraModel(P)
    u, v, ok = m.project(world_point(pose, L, 0.0), m.pose_from(*pose))
    assert ok[0]
    assert u[0] == pytest.approx(C, abs=1e-9) and v[0] == pytest.approx(C, abs=1e-9)


@pytest.mark.parametrize('pose', POSES)
@pytest.mark.parametrize('forward, left', [(L, 0.01), (L, -0.03), (0.15, 0.0), (0.4, 0.0),
                                           (0.3, 0.05), (0.12, -0.04), (0.9, 0.2)])
def test_offset_floor_points_land_where_hand_geometry_puts_them(pose, forward, left):
    m = CameraModel(P)
    u, v, ok = m.project(world_point(pose, forward, left), m.pose_from(*pose))
    hu, hv = hand_pixel(forward, left)
    assert ok[0]
    assert abs(u[0] - hu) < 0.5 and abs(v[0] - hv) < 0.5
    assert u[0] == pytest.approx(hu, abs=1e-6) and v[0] == pytest.approx(hv, abs=1e-6)


def test_rep103_directions_left_is_left_far_is_up():
    m = CameraModel(P)
    pose = m.pose_from(*POSES[1])
    pts = np.stack([world_point(POSES[1], L, 0.02), world_point(POSES[1], L, -0.02),
                    world_point(POSES[1], 0.4, 0.0), world_point(POSES[1], 0.15, 0.0)])
    u, v, _ = m.project(pts, pose)
    assert u[0] < C < u[1]          # left of the arm -> left columns
    assert v[2] < C < v[3]          # farther -> upper rows (row 0 farthest)
    # the optical frame's z is the viewing direction: the camera looks down at the floor
    assert pose.rotation[2, 2] == pytest.approx(-math.sin(math.atan(H / L)))
    assert np.allclose(pose.rotation.T @ pose.rotation, np.eye(3))
    assert np.linalg.det(pose.rotation) == pytest.approx(1.0)


def test_centre_row_lateral_offset_is_x_times_d():
    m = CameraModel(P)
    d = math.hypot(H, L)
    for du in (-40.0, -7.3, 12.0, 55.0):
        fx, fy, ok = m.floor_point(np.array([C + du]), np.array([C]))
        assert ok[0]
        assert fx[0] == pytest.approx(L)
        assert fy[0] == pytest.approx(-du / F * d)


def test_points_behind_the_camera_are_not_valid():
    m = CameraModel(P)
    pose = m.pose_from(*POSES[0])
    u, v, ok = m.project(np.array([world_point(POSES[0], -0.5, 0.0) + [0, 0, 0.5]]), pose)
    assert not ok[0] and math.isnan(u[0]) and math.isnan(v[0])


def test_ground_rays_round_trip_to_their_pixels():
    m = CameraModel(P)
    rays = m.ground_rays
    assert rays.valid.all()  # default optics: every pixel sees the floor
    pose_t = POSES[2]
    pose = m.pose_from(*pose_t)
    x, y, th, arm = pose_t
    psi = th + arm
    c, s = math.cos(psi), math.sin(psi)
    bx, by = rays.x.astype(float), rays.y.astype(float)
    pts = np.stack([pose.pan_x + c * bx - s * by, pose.pan_y + s * bx + c * by, np.zeros_like(bx)], -1)
    u, v, ok = m.project(pts.reshape(-1, 3), pose)
    vv, uu = np.mgrid[0:128, 0:128]
    assert ok.all()
    assert np.max(np.abs(u - uu.ravel())) < 2e-3 and np.max(np.abs(v - vv.ravel())) < 2e-3


def test_footprints_from_ray_geometry():
    m = CameraModel(P)
    rays = m.ground_rays
    # footprint width = depth along the optical axis / f, depth from the row's depression angle
    for row in (0, 63, 64, 127):
        off = math.atan((row - C) / F)
        forward = H / math.tan(math.atan(H / L) + off)
        depth = math.hypot(forward, H) * math.cos(off)
        assert rays.footprint_width[row, 10] == pytest.approx(depth / F, rel=1e-5)
        assert rays.x[row, 10] == pytest.approx(forward, rel=1e-5)
    # footprints grow with distance: far rows are wider and much longer
    assert rays.footprint_width[0, 64] > rays.footprint_width[63, 64] > rays.footprint_width[127, 64]
    assert rays.footprint_length[0, 64] > 5 * rays.footprint_length[127, 64]
    # along a row the floor points lie on one line perpendicular to the arm
    assert np.ptp(rays.x[40]) < 1e-6


def test_rays_above_the_horizon_are_not_valid():
    wide = CameraParams(camera_height=0.03, look_ahead=0.5, focal_px=60.0)  # tilt 3.4 deg, half FOV 47 deg
    rays = CameraModel(wide).ground_rays
    assert not rays.valid[0].any() and rays.valid[-1].all()
    assert np.all(rays.x[~rays.valid] == 0.0) and np.isinf(rays.range[~rays.valid]).all()


def test_bad_inputs_raise_camera_errors():
    m = CameraModel(P)
    pose = m.pose_from(*POSES[0])
    with pytest.raises(InvalidPointsError):
        m.project(np.zeros((4, 2)), pose)
    with pytest.raises(InvalidPointsError):
        m.project(np.array([[0.0, float('nan'), 0.0]]), pose)
    with pytest.raises(InvalidPoseError):
        m.pose_from(0.0, float('inf'), 0.0, 0.0)
    assert issubclass(InvalidPoseError, CameraError) and issubclass(InvalidPointsError, CameraError)


def test_intrinsics_match_camera_info_layout():
    k = CameraModel(P).intrinsics
    assert k.k_row_major() == [F, 0.0, C, 0.0, F, C, 0.0, 0.0, 1.0]
    assert k.p_row_major() == [F, 0.0, C, 0.0, 0.0, F, C, 0.0, 0.0, 0.0, 1.0, 0.0]
