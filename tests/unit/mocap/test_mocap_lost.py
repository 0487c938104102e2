"""Lost markers: occlusion dropouts and the capture volume give NaN and are counted."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from mocap_motion import circle_run, quiet, run
from ssm_mocap.core import MarkerStatus, MocapEmulator, MocapParams


def _nan_runs(lost: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], lost.astype(int), [0]))))
    return [(int(a), int(b - a)) for a, b in zip(edges[::2], edges[1::2])]


def test_no_occlusion_by_default():
    samples = circle_run(MocapParams(), 3001)
    assert all(np.isfinite(s.positions).all() for s in samples)
    assert all(s.status == (MarkerStatus.VISIBLE, MarkerStatus.VISIBLE) for s in samples)


def test_dropouts_are_nan_runs_of_the_configured_length():
    length = 7
    params = replace(MocapParams(), occlusion_probability=0.01, occlusion_length=length)
    emulator = MocapEmulator(params)
    samples = run(emulator, (k * 1_000_000 for k in range(20_001)))
    pos = np.array([s.positions for s in samples])
    for m in range(2):
        nan = np.isnan(pos[:, m, :])
        assert (nan.all(axis=1) == nan.any(axis=1)).all()     # x, y and z lost together
        lost = nan.all(axis=1)
        runs = _nan_runs(lost)
        assert len(runs) > 20
        complete = [r for r in runs if r[0] + r[1] < len(samples)]
        assert all(n % length == 0 for _, n in complete)     # back-to-back dropouts join
        assert sum(n == length for _, n in complete) > 0.8 * len(complete)
        assert emulator.occluded[m] == int(lost.sum())
        status = np.array([s.status[m] for s in samples])
        assert ((status == MarkerStatus.OCCLUDED) == lost).all()
    front, rear = (np.isnan(pos[:, m, 0]) for m in range(2))
    assert not np.array_equal(front, rear)                    # markers drop out independently


def test_always_occluded():
    samples = circle_run(replace(MocapParams(), occlusion_probability=1.0), 101)
    assert all(np.isnan(s.positions).all() for s in samples)


def test_markers_outside_the_capture_volume_are_lost_and_counted():
    # the circle spans x in [-1, 0]: a box ending at x = -0.5 loses half of every lap
    params = quiet(volume_max=(-0.5, 1.1, 1.0))
    emulator = MocapEmulator(params)
    samples = run(emulator, (k * 1_000_000 for k in range(3001)))
    for m in range(2):
        outside = np.array([s.truth[m, 0] > -0.5 for s in samples])
        lost = np.array([np.isnan(s.positions[m]).all() for s in samples])
        assert 0.3 < outside.mean() < 0.7
        assert (lost == outside).all()
        assert emulator.out_of_volume[m] == int(outside.sum())
        assert all((s.status[m] == MarkerStatus.OUT_OF_VOLUME) == o for s, o in zip(samples, outside))
    assert emulator.occluded == [0, 0]


def test_height_outside_the_volume_loses_both_markers():
    samples = circle_run(quiet(marker_height=1.5), 11)
    assert all(s.status == (MarkerStatus.OUT_OF_VOLUME,) * 2 for s in samples)
