"""Camera intrinsics as the controller sees them, and the tape bearing on the floor.

Bearing of the tape point on the reference (centre) row, relative to the arm, in the floor
plane (derivation in docs/CAMERA_AND_CONTROL.md): the camera at height h is tilted down so
its optical axis meets the floor at look-ahead L; the centre row's rays ``(x, 0, 1)`` with
``x = (u - cx) / fx`` span the plane that contains the optical axis and the camera's
horizontal x axis, so they meet the floor on the line at distance L along the arm, at
lateral offset ``x * D`` (to the right for x > 0), ``D = sqrt(h^2 + L^2)``. Seen from the
pan axis, that point lies at

    bearing = atan2(-x * D, L)    [rad], positive to the left (counter-clockwise).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from ssm_controller.core.errors import IntrinsicsError


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of the incoming frames.

    Attributes:
        fx: focal length along columns [px].  cx: principal point column [px].
        cy: principal point row [px]; its row is the reference row of the detection.
        width: image width [px].  height: image height [px].
    """

    fx: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        ok = (all(math.isfinite(v) for v in (self.fx, self.cx, self.cy)) and self.fx > 0.0
              and self.width > 0 and self.height > 0
              and 0.0 <= self.cx <= self.width - 1 and 0.0 <= self.cy <= self.height - 1)
        if not ok:
            raise IntrinsicsError(f'unusable intrinsics fx={self.fx} px, principal point ({self.cx}, '
                                  f'{self.cy}) px, size {self.width} x {self.height}: need fx > 0 and '
                                  'the principal point inside the image')

    @classmethod
    def from_k(cls, k: Sequence[float], width: int, height: int) -> 'Intrinsics':
        """From the 9 row-major numbers of ``sensor_msgs/CameraInfo.k`` and the image size [px]."""
        if len(k) != 9:
            raise IntrinsicsError(f'CameraInfo.k needs 9 numbers, got {len(k)}')
        return cls(float(k[0]), float(k[2]), float(k[5]), int(width), int(height))


def bearing_from_offset(offset_px: float, fx: float, camera_height: float, look_ahead: float) -> float:
    """Floor bearing [rad] (positive left) of the tape seen ``offset_px`` [px] right of cx.

    Args:
        offset_px: tape centre column minus cx on the reference row [px].
        fx: focal length [px].
        camera_height: h [m].  look_ahead: L [m].
    """
    x = offset_px / fx
    return math.atan2(-x * math.hypot(camera_height, look_ahead), look_ahead)
