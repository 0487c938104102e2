"""Bad states are refused with a MocapError and leave the emulator unchanged."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mocap_motion import circle_state, positions
from ssm_mocap.core import MocapEmulator, MocapError, MocapParams, NonFiniteStateError, StampOrderError


def _clean(n: int) -> list:
    emulator = MocapEmulator(MocapParams())
    out = []
    for k in range(n):
        out += emulator.feed(k * 1_000_000, *circle_state(k / 1000))
    return out


@pytest.mark.parametrize('index', range(6))
@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_state_is_refused(index, bad):
    emulator = MocapEmulator(MocapParams())
    out = []
    for k in range(40):
        state = list(circle_state(k / 1000))
        if k == 20:
            state[index] = bad
            with pytest.raises(NonFiniteStateError, match='non-finite'):
                emulator.feed(k * 1_000_000, *state)
            continue
        out += emulator.feed(k * 1_000_000, *state)
    assert [s.n for s in out] == list(range(10))
    reference = {s.n: s for s in _clean(40)}
    # samples away from the refused state are as in a clean run (same noise sequence)
    assert np.array_equal(positions(out[:4]), positions([reference[n] for n in range(4)]))
    # across the gap the Hermite step is 2 ms: still far below the measuring error
    assert np.allclose(positions(out), positions([reference[s.n] for s in out]), rtol=0, atol=1e-10)


@pytest.mark.parametrize('stamp', [5_000_000, 4_999_999, 0])
def test_repeated_or_backward_stamp_is_refused(stamp):
    emulator = MocapEmulator(MocapParams())
    out = []
    for k in range(6):
        out += emulator.feed(k * 1_000_000, *circle_state(k / 1000))
    with pytest.raises(StampOrderError, match='not after'):
        emulator.feed(stamp, *circle_state(stamp / 1e9))
    assert emulator.last_state_ns == 5_000_000
    for k in range(6, 40):
        out += emulator.feed(k * 1_000_000, *circle_state(k / 1000))
    assert np.array_equal(positions(out), positions(_clean(40)))


def test_negative_stamp_is_refused():
    with pytest.raises(StampOrderError):
        MocapEmulator(MocapParams()).feed(-1, *circle_state(0.0))


def test_errors_share_one_base():
    assert issubclass(NonFiniteStateError, MocapError)
    assert issubclass(StampOrderError, MocapError)
