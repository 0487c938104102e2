"""ControllerParams: agreement with the camera's defaults, refused values."""
from __future__ import annotations

from pathlib import Path

import pytest

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_common.params import ParameterError, from_flat, iter_params
from ssm_controller.core.params import ControllerParams

YAML = Path(__file__).resolve().parents[3] / 'ros2_ws/src/ssm_controller/config/controller.yaml'


def test_mounting_and_fallback_intrinsics_equal_the_camera_defaults():
    p, cam = ControllerParams(), CameraParams()
    k = CameraModel(cam).intrinsics
    assert (p.camera_height, p.look_ahead) == (cam.camera_height, cam.look_ahead)
    assert (p.focal_px, p.cx, p.cy) == (k.fx, k.cx, k.cy)
    assert (p.image_width, p.image_height) == (k.width, k.height)


def test_gains_and_ratio_are_dynamic_mounting_is_not():
    dynamic = {q.name for q in iter_params(ControllerParams) if q.spec.dynamic}
    assert {'kp', 'kd', 'ki', 'rear_ratio'} <= dynamic
    assert not {'camera_height', 'look_ahead', 'focal_px', 'lost_timeout'} & dynamic


def test_ssm_defaults():
    p = ControllerParams()
    assert p.rear_ratio == -2.0 and p.kp == 1.0
    assert p.lost_timeout == 0.05 and p.log_period == 0.01


@pytest.mark.parametrize('values, name', [
    ({'rear_ratio': 0.5}, 'rear_ratio'),
    ({'rear_ratio': -4.5}, 'rear_ratio'),
    ({'detect.threshold_mode': 'adaptive'}, 'detect.threshold_mode'),
    ({'detect.min_stripe_px': 50, 'detect.max_stripe_px': 40}, 'detect.min_stripe_px'),
    ({'cx': 200.0}, 'principal point'),
    ({'kp': float('inf')}, 'kp'),
    ({'detect.fit_order': 3}, 'detect.fit_order'),
])
def test_bad_values_are_refused_naming_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        from_flat(ControllerParams, values)
    assert str(info.value).startswith(name)
