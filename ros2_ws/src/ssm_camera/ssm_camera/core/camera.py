"""Pinhole model of the arm camera: intrinsics, mounting, pose, projection, floor rays.

Frames
------
* ``course``: world, x right, y up, z up out of the floor [m].
* camera **body** frame: origin on the floor under the pan axis (the front axle centre
  P = CG + l_f (cos theta, sin theta)), x forward along the arm direction
  ``psi = theta + arm_angle``, y to the left, z up. The optical centre is at (0, 0, h).
* ``camera_optical`` (REP-103): x right, y down, z forward along the optical axis. The
  camera is tilted down by ``tilt = atan(h / L)`` about the body y axis, so the optical axis
  meets the floor at (L, 0, 0) of the body frame, the sensor point at arm length L.

Pixels: column ``u`` grows to the right, row ``v`` downwards, the centre of pixel (i, j)
is at u = j, v = i; the principal point (cx, cy) = (63.5, 63.5) is the image centre. Row 0
(top) looks farthest, column 0 (left) looks to the left of the arm.

Every pixel's ray is intersected with the floor once (``ground_rays``); per frame the
renderer only moves those body-frame floor points by the 2D pose of the body frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ssm_camera.core.errors import InvalidPointsError, InvalidPoseError
from ssm_camera.core.params import CameraParams

_MIN_DOWN = 1e-6  # rays whose downward slope is below this never reach the floor [-]
_MIN_DEPTH = 1e-9  # points closer than this in front of the camera are not projected [m]


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics without distortion (plumb_bob, zero coefficients).

    Attributes:
        fx: focal length along u [px].  fy: focal length along v [px].
        cx: principal point column [px].  cy: principal point row [px].
        width: image width [px].  height: image height [px].
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @property
    def matrix(self) -> np.ndarray:
        """The 3 x 3 camera matrix K [px]."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def k_row_major(self) -> list[float]:
        """K as the 9 row-major numbers of ``sensor_msgs/CameraInfo.k``."""
        return [float(v) for v in self.matrix.ravel()]

    def p_row_major(self) -> list[float]:
        """Projection matrix P = [K | 0] as the 12 numbers of ``CameraInfo.p``."""
        return [float(v) for v in np.hstack([self.matrix, np.zeros((3, 1))]).ravel()]


@dataclass(frozen=True, eq=False)
class CameraPose:
    """Where the camera is at one instant.

    Attributes:
        position: optical centre in the course frame, shape (3,) [m].
        rotation: 3 x 3 rotation course <- optical; its columns are the optical x, y, z axes
            expressed in the course frame [-].
        pan_x: x of the pan axis (front axle centre) on the floor [m].
        pan_y: y of the pan axis on the floor [m].
        heading: direction of the arm in the course frame, theta + arm_angle [rad].
    """

    position: np.ndarray
    rotation: np.ndarray
    pan_x: float
    pan_y: float
    heading: float


@dataclass(frozen=True, eq=False)
class GroundRays:
    """Floor intersections of every pixel-centre ray in the camera body frame.

    All arrays have the image shape (height, width), index [v, u].

    Attributes:
        x: forward coordinate of the floor point [m] (0 where not ``valid``).
        y: left coordinate of the floor point [m] (0 where not ``valid``).
        valid: True where the ray goes down and meets the floor.
        footprint_width: lateral size of the pixel's floor footprint, measured along its
            row (rows map to floor lines perpendicular to the arm), ``range / fx`` [m].
        footprint_length: size of the footprint along the arm between the pixel's upper and
            lower edge rays [m] (inf where the upper edge is above the horizon).
        range: distance from the optical centre to the floor point [m] (inf where not valid).
    """

    x: np.ndarray
    y: np.ndarray
    valid: np.ndarray
    footprint_width: np.ndarray
    footprint_length: np.ndarray
    range: np.ndarray


def _check_finite(**values: float) -> None:
    for name, value in values.items():
        if not math.isfinite(value):
            raise InvalidPoseError(f'{name} = {value!r} is not a finite number; the camera pose needs '
                                   'finite x, y [m], theta and arm_angle [rad]')


class CameraModel:
    """Pinhole camera on the sensor arm (see module docstring for frames).

    Args:
        params: mounting, focal length and image size.
    """

    def __init__(self, params: CameraParams) -> None:
        self.params = params
        n = params.image_size
        c = (n - 1) / 2.0
        self.intrinsics = Intrinsics(params.focal_px, params.focal_px, c, c, n, n)
        self.height = params.camera_height
        self.look_ahead = params.look_ahead
        self.arm_offset = params.vehicle.l_f
        self.tilt = math.atan2(params.camera_height, params.look_ahead)
        """Downward tilt of the optical axis below the horizontal [rad]."""
        self.axis_distance = math.hypot(params.camera_height, params.look_ahead)
        """Distance from the optical centre to the sensor point on the floor, D [m]."""
        st, ct = math.sin(self.tilt), math.cos(self.tilt)
        # body <- optical: columns are optical x (right), y (down), z (forward) in the body frame
        self.body_from_optical = np.array([[0.0, -st, ct],
                                           [-1.0, 0.0, 0.0],
                                           [0.0, -ct, -st]])

    # --- pose and projection ----------------------------------------------------------
    def pose_from(self, x: float, y: float, theta: float, arm_angle: float) -> CameraPose:
        """Camera pose for the CG at (x, y) [m], yaw ``theta`` and arm angle ``arm_angle`` [rad]."""
        _check_finite(x=x, y=y, theta=theta, arm_angle=arm_angle)
        px = x + self.arm_offset * math.cos(theta)
        py = y + self.arm_offset * math.sin(theta)
        psi = theta + arm_angle
        c, s = math.cos(psi), math.sin(psi)
        course_from_body = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        rotation = course_from_body @ self.body_from_optical
        return CameraPose(np.array([px, py, self.height]), rotation, px, py, psi)

    def project(self, points_course: np.ndarray, pose: CameraPose
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pixel coordinates of course-frame points.

        Args:
            points_course: N x 3 points [m] (a single point of shape (3,) is accepted).
            pose: from :meth:`pose_from`.

        Returns:
            ``(u, v, valid)``: column and row [px] (NaN where not valid) and a boolean mask of
            the points in front of the camera. Use :meth:`in_image` for the image bounds.
        """
        pts = np.asarray(points_course, dtype=float)
        if pts.ndim == 1:
            pts = pts[None, :]
        if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
            raise InvalidPointsError(f'project needs an N x 3 array of finite course points [m], got '
                                     f'shape {np.shape(points_course)}')
        cam = (pts - pose.position) @ pose.rotation  # rows: R^T (p - C)
        z = cam[:, 2]
        valid = z > _MIN_DEPTH
        zs = np.where(valid, z, 1.0)
        k = self.intrinsics
        u = np.where(valid, k.cx + k.fx * cam[:, 0] / zs, np.nan)
        v = np.where(valid, k.cy + k.fy * cam[:, 1] / zs, np.nan)
        return u, v, valid

    def in_image(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """True where (u, v) [px] lies on the sensor (pixel centres -0.5 .. size - 0.5)."""
        k = self.intrinsics
        u = np.asarray(u)
        v = np.asarray(v)
        with np.errstate(invalid='ignore'):
            return (u >= -0.5) & (u <= k.width - 0.5) & (v >= -0.5) & (v <= k.height - 0.5)

    # --- floor intersections ----------------------------------------------------------
    def floor_point(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Body-frame floor point (x forward, y left) [m] seen at pixel (u, v) [px].

        Returns ``(x, y, valid)``; x and y are NaN where the ray does not meet the floor.
        """
        k = self.intrinsics
        xo = (np.asarray(u, dtype=float) - k.cx) / k.fx
        yo = (np.asarray(v, dtype=float) - k.cy) / k.fy
        st, ct = math.sin(self.tilt), math.cos(self.tilt)
        down = yo * ct + st  # downward component of the ray (xo, yo, 1) in the body frame
        valid = down > _MIN_DOWN
        lam = np.where(valid, self.height / np.where(valid, down, 1.0), np.nan)
        return lam * (ct - yo * st), -lam * xo, valid

    @cached_property
    def ground_rays(self) -> GroundRays:
        """Per-pixel floor points and footprints in the body frame, computed once."""
        k = self.intrinsics
        vv, uu = np.meshgrid(np.arange(k.height, dtype=float), np.arange(k.width, dtype=float),
                             indexing='ij')
        x, y, valid = self.floor_point(uu, vv)
        st, ct = math.sin(self.tilt), math.cos(self.tilt)
        yo = (vv - k.cy) / k.fy
        xo = (uu - k.cx) / k.fx
        down = yo * ct + st
        lam = np.where(valid, self.height / np.where(valid, down, 1.0), np.inf)
        rng = lam * np.sqrt(1.0 + xo * xo + yo * yo)
        width = lam / k.fx
        x_top, _, ok_top = self.floor_point(uu, vv - 0.5)
        x_bottom, _, _ = self.floor_point(uu, vv + 0.5)
        length = np.where(ok_top, x_top - x_bottom, np.inf)
        zero = np.zeros_like(x)
        return GroundRays(
            x=np.where(valid, x, zero).astype(np.float32),
            y=np.where(valid, y, zero).astype(np.float32),
            valid=valid,
            footprint_width=np.where(valid, width, np.inf).astype(np.float32),
            footprint_length=length.astype(np.float32),
            range=np.where(valid, rng, np.inf),
        )

    def describe(self) -> dict[str, float]:
        """Derived optics for documentation: tilt, fields of view, tape width on the centre row."""
        k = self.intrinsics
        half_h = math.atan((k.width / 2.0) / k.fx)
        half_v = math.atan((k.height / 2.0) / k.fy)
        edge_bearing = math.atan((k.width / 2.0) / k.fx * self.axis_distance / self.look_ahead)
        return {
            'tilt_deg': math.degrees(self.tilt),
            'hfov_deg': math.degrees(2 * half_h),
            'vfov_deg': math.degrees(2 * half_v),
            'axis_distance_m': self.axis_distance,
            'centre_row_bearing_half_range_deg': math.degrees(edge_bearing),
            'top_row_below_horizon_deg': math.degrees(self.tilt - half_v),
            'px_per_m_lateral_at_centre_row': k.fx / self.axis_distance,
        }
