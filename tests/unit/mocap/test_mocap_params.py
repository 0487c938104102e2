"""MocapParams: ranges and cross-field rules."""
from __future__ import annotations

from pathlib import Path

import pytest

from ssm_common.params import ParameterError, from_flat
from ssm_mocap.core import MocapParams

YAML = Path(__file__).resolve().parents[3] / 'ros2_ws/src/ssm_mocap/config/mocap.yaml'


def test_defaults_model_the_proreflex():
    p = MocapParams()
    assert p.sample_rate == 240
    assert p.noise_limit == pytest.approx(0.2e-3)
    assert p.noise_limit / p.noise_sigma == pytest.approx(3.0, rel=1e-3)
    assert (p.vehicle.l_f, p.vehicle.l_r) == (0.075, 0.15)


@pytest.mark.parametrize('values, name', [
    ({'volume_min': [0.0, 0.0, 0.0], 'volume_max': [1.0, 0.0, 1.0]}, 'volume_min/volume_max'),
    ({'volume_min': [0.0, 0.0]}, 'volume_min'),
    ({'noise_sigma': 1e-4, 'noise_limit': 5e-5}, 'noise_limit'),
    ({'noise_sigma': -1e-4}, 'noise_sigma'),
    ({'sample_rate': 0}, 'sample_rate'),
    ({'occlusion_probability': 1.5}, 'occlusion_probability'),
    ({'occlusion_length': 0}, 'occlusion_length'),
    ({'noise_limit': float('nan')}, 'noise_limit'),
])
def test_bad_values_are_refused_naming_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        from_flat(MocapParams, values)
    assert str(info.value).startswith(name)


def test_noise_off_needs_no_limit_rule():
    p = from_flat(MocapParams, {'noise_sigma': 0.0, 'noise_limit': 1e-6})
    assert p.noise_sigma == 0.0
