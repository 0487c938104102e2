"""Measuring error over a long capture: truncated Gaussian, |e| <= 0.2 mm, and seeding."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mocap_motion import circle_run, positions, run, truth_at
from ssm_mocap.core import MocapEmulator, MocapParams, truncated_sigma

N_STATES = 30_001  # 30 s: 7201 samples x 2 markers x 3 axes = 43206 errors


@pytest.fixture(scope='module')
def capture():
    params = MocapParams()
    samples = circle_run(params, N_STATES)
    return params, samples, positions(samples) - truth_at(samples, params)


def test_spread_mean_and_limit(capture):
    params, samples, error = capture
    assert len(samples) == 7201 and np.isfinite(error).all()
    spread = truncated_sigma(params.noise_sigma, params.noise_limit)
    assert spread == pytest.approx(6.578e-5, rel=1e-3)        # 0.0658 mm documented
    assert error.std() == pytest.approx(spread, rel=0.025)
    assert abs(error.mean()) < 0.02e-3
    assert np.abs(error).max() <= 0.2e-3
    assert np.abs(error).max() > 0.18e-3                      # truncated at the limit, not below
    for axis in range(3):                                     # every axis gets its own error
        assert error[:, :, axis].std() == pytest.approx(spread, rel=0.05)


def test_errors_are_uncorrelated_between_axes_and_samples(capture):
    _, _, error = capture
    flat = error.reshape(len(error), 6)
    corr = np.corrcoef(flat.T)
    assert np.abs(corr - np.eye(6)).max() < 0.05
    lag1 = np.corrcoef(flat[:-1, 0], flat[1:, 0])[0, 1]
    assert abs(lag1) < 0.05


def test_tight_truncation_is_redrawn_not_clipped():
    params = replace(MocapParams(), noise_sigma=1e-4, noise_limit=1e-4)
    samples = circle_run(params, 2001)
    error = positions(samples) - truth_at(samples, params)
    assert np.abs(error).max() <= 1e-4
    assert np.mean(np.abs(error) > 0.999e-4) < 0.01           # clipping would pile up at the limit


def test_same_seed_same_capture_other_seed_other_capture():
    params = replace(MocapParams(), occlusion_probability=0.02)
    a = positions(circle_run(params, 1001))
    b = positions(circle_run(params, 1001))
    c = positions(circle_run(params, 1001, seed=1))
    d = positions(circle_run(replace(params, seed=1), 1001))
    assert np.array_equal(a, b, equal_nan=True)
    assert not np.array_equal(a, c, equal_nan=True)
    assert np.array_equal(c, d, equal_nan=True)


def test_error_of_sample_n_does_not_depend_on_the_state_spacing():
    params = MocapParams()
    fine = run(MocapEmulator(params), range(0, 200_000_001, 1_000_000))
    coarse = run(MocapEmulator(params), range(0, 200_000_001, 2_000_000))
    assert [s.n for s in fine] == [s.n for s in coarse]
    e_fine = positions(fine) - np.array([s.truth for s in fine])
    e_coarse = positions(coarse) - np.array([s.truth for s in coarse])
    assert np.abs(e_fine).max() > 1e-5
    assert np.allclose(e_fine, e_coarse, rtol=0.0, atol=1e-15)  # same draws, rounding apart
