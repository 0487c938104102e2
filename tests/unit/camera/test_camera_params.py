"""CameraParams: cross-field rules and the chosen optics' derived numbers."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from ssm_common.params import ParameterError, from_flat
from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams

YAML = Path(__file__).resolve().parents[3] / 'ros2_ws/src/ssm_camera/config/camera.yaml'


@pytest.mark.parametrize('values, name', [
    ({'tape_level': 20, 'background_level': 20}, 'tape_level'),
    ({'course.tape_gaps': [0.1, 0.2, 0.3]}, 'course.tape_gaps'),
    ({'course.tape_gaps': [0.3, 0.2]}, 'course'),
    ({'image_size': 64}, 'image_size'),
    ({'focal_px': float('nan')}, 'focal_px'),
    ({'camera_height': 0.0}, 'camera_height'),
])
def test_bad_values_are_refused_naming_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        from_flat(CameraParams, values)
    assert str(info.value).startswith(name)


def test_gaps_reach_the_course():
    p = from_flat(CameraParams, {'course.tape_gaps': [0.1, 0.2, 1.0, 1.5]})
    assert p.course.build().gaps == ((0.1, 0.2), (1.0, 1.5))


def test_default_optics_meet_the_design_targets():
    p = CameraParams()
    m = CameraModel(p)
    d = m.describe()
    assert math.tan(m.tilt) == pytest.approx(p.camera_height / p.look_ahead)
    tape_px = p.focal_px * 0.02 / math.hypot(p.camera_height, p.look_ahead)
    assert 10.0 <= tape_px <= 25.0                         # tape 10..25 px on the centre row
    assert d['centre_row_bearing_half_range_deg'] > 20.0   # curve entry: arm lag + 13 deg chord
    assert d['top_row_below_horizon_deg'] > 3.0            # whole image on the floor
    assert m.intrinsics.cx == m.intrinsics.cy == 63.5
    assert (m.intrinsics.width, m.intrinsics.height) == (128, 128)
