"""Sample instants and stamps: exactly n / 240 s, from n = 0, as far as the states reach."""
from __future__ import annotations

from fractions import Fraction

import pytest

from mocap_motion import circle_run, quiet, run
from ssm_mocap.core import MocapEmulator, MocapParams, sample_stamp_ns, samples_up_to


@pytest.mark.parametrize('n_states', [1, 2, 4, 5, 6, 7, 24, 25, 26, 250, 1000, 1001, 4167])
def test_count_of_samples_for_n_ms_of_states(n_states):
    samples = circle_run(quiet(), n_states)
    assert len(samples) == (n_states - 1) * 240 // 1000 + 1
    assert len(samples) == samples_up_to((n_states - 1) * 1_000_000)
    assert [s.n for s in samples] == list(range(len(samples)))


def test_stamps_are_n_over_240_rounded_to_the_ns():
    samples = circle_run(quiet(), 3001)
    for s in samples:
        assert s.t_ns == (s.n * 1_000_000_000 + 120) // 240
        assert s.t_ns == round(Fraction(s.n * 1_000_000_000, 240))
    assert samples[1].t_ns == 4_166_667 and samples[2].t_ns == 8_333_333
    assert samples[6].t_ns == 25_000_000


def test_sample_on_a_state_comes_with_that_state():
    emulator = MocapEmulator(quiet())
    assert len(run(emulator, [0])) == 1                      # t_0 = 0 is on the first state
    assert run(emulator, [k * 1_000_000 for k in range(1, 25)])[-1].n == 5  # t_5 = 20.83 ms
    got = run(emulator, [25_000_000])                        # t_6 = 25 ms exactly
    assert [s.n for s in got] == [6]


def test_late_first_state_starts_at_the_next_sample_instant():
    emulator = MocapEmulator(quiet())
    samples = run(emulator, [k * 1_000_000 for k in range(3, 30)])
    assert samples[0].n == 1                                 # t_1 = 4.17 ms is the first >= 3 ms
    assert [s.n for s in samples] == list(range(1, samples_up_to(29_000_000)))


def test_irregular_state_spacing_gives_every_sample_once():
    stamps = [0, 1_000_000, 7_000_000, 7_300_000, 8_400_000, 30_000_000, 30_000_001]
    samples = run(MocapEmulator(quiet()), stamps)
    assert [s.n for s in samples] == list(range(samples_up_to(30_000_001)))


@pytest.mark.parametrize('rate', [1, 100, 240, 333, 1000])
def test_other_rates(rate):
    samples = circle_run(quiet(MocapParams(sample_rate=rate)), 2000)
    assert len(samples) == 1999 * rate // 1000 + 1
    assert all(s.t_ns == sample_stamp_ns(s.n, rate) == round(Fraction(s.n * 10**9, rate))
               for s in samples)
