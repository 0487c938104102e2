"""Tyre curve: eqs. (8)/(9) minus their offset, odd, saturated beyond the fitted range."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.errors import SimError
from ssm_vehicle_sim.core.params import TyreParams
from ssm_vehicle_sim.core.tyre import TyreCurve

EQ8 = (-2.146e-5, 1.824e-3, -5.923e-2, 0.958, 8.391e-2)
EQ9 = (-2.542e-5, 2.183e-3, -7.066e-2, 1.118, 5.146e-2)


def printed(coeffs, b):
    """The printed polynomial, written term by term as in the paper."""
    c4, c3, c2, c1, c0 = coeffs
    return c4 * b ** 4 + c3 * b ** 3 + c2 * b ** 2 + c1 * b + c0


def test_defaults_are_the_printed_coefficients():
    t = TyreParams()
    assert t.front_coefficients == EQ8
    assert t.rear_coefficients == EQ9
    assert t.beta_fit_max == 30.0


@pytest.mark.parametrize('coeffs', [EQ8, EQ9])
def test_zero_at_zero_and_odd(coeffs):
    curve = TyreCurve(coeffs, 30.0)
    assert curve.static_force(0.0) == 0.0
    for b in (0.01, 0.5, 3.0, 12.5, 29.9, 30.0, 45.0, 80.0):
        assert curve.static_force(-b) == -curve.static_force(b)
        assert curve.static_force(b) > 0.0


@pytest.mark.parametrize('coeffs', [EQ8, EQ9])
def test_matches_printed_equation_minus_offset_in_fitted_range(coeffs):
    curve = TyreCurve(coeffs, 30.0)
    for b in (0.1, 1.0, 2.0, 5.0, 10.0, 17.3, 25.0, 29.99):
        assert curve.static_force(b) == pytest.approx(printed(coeffs, b) - coeffs[4], rel=1e-12)
        assert curve.static_force(-b) == pytest.approx(-(printed(coeffs, b) - coeffs[4]), rel=1e-12)


@pytest.mark.parametrize('coeffs', [EQ8, EQ9])
def test_saturates_outside_fitted_range(coeffs):
    curve = TyreCurve(coeffs, 30.0)
    held = printed(coeffs, 30.0) - coeffs[4]
    for b in (30.0, 30.5, 40.0, 60.0, 89.0, 1000.0):
        assert curve.static_force(b) == pytest.approx(held, rel=1e-12)
        assert curve.static_force(-b) == pytest.approx(-held, rel=1e-12)
    # the raw quartic turns down beyond its range; the model does not follow it
    assert printed(coeffs, 60.0) - coeffs[4] < held


def test_fit_max_is_a_parameter():
    curve = TyreCurve(EQ9, 10.0)
    assert curve.static_force(20.0) == pytest.approx(printed(EQ9, 10.0) - EQ9[4], rel=1e-12)


def test_continuous_at_the_saturation_point():
    curve = TyreCurve(EQ8, 30.0)
    assert curve.static_force(30.0 - 1e-9) == pytest.approx(curve.static_force(30.0 + 1e-9), abs=1e-8)


def test_axle_force_opposes_slip_and_counts_both_tyres():
    curve = TyreCurve(EQ9, 30.0)
    beta = math.radians(4.0)
    f = curve.axle_force(beta, 0.54, 2)
    assert f == pytest.approx(-2 * 0.54 * (printed(EQ9, 4.0) - EQ9[4]), rel=1e-12)
    assert f < 0.0
    assert curve.axle_force(-beta, 0.54, 2) == -f


def test_rejects_bad_curves():
    with pytest.raises(SimError):
        TyreCurve(EQ8[:4], 30.0)
    with pytest.raises(SimError):
        TyreCurve(EQ8, 0.0)
