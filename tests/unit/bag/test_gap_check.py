"""check_stamps (numpy, whole sequence) against GapCounter.feed (one stamp at a time, the
definition the recorder uses live) on random sequences with holes, repeats, reversals and
off-grid stamps, for every grid kind."""
from __future__ import annotations

import numpy as np
import pytest

from ssm_bag.gaps import GapCounter, check_stamps
from ssm_common.topics import NS_PER_MS, TOPICS, mocap_stamp, spec_for

SPECS = {'period 1 ms': TOPICS['/ssm/vehicle/odom'], 'period 10 ms': TOPICS['/ssm/controller/log'],
         'mocap': TOPICS['/ssm/mocap/markers'], 'none': spec_for('/x', 'std_msgs/msg/String')}


def _fed(spec, stamps):
    g = GapCounter(spec)
    for t in stamps:
        g.feed(int(t))
    return g


def _messy(spec, rng, n):
    """A grid sequence of n stamps with holes, repeats, steps back and off-grid stamps."""
    if spec.grid == 'mocap':
        grid = np.array([mocap_stamp(k) for k in range(3 * n)], dtype=np.int64)
    else:
        grid = np.arange(3 * n, dtype=np.int64) * (spec.period_ns if spec.grid == 'period'
                                                   else NS_PER_MS)
    idx = np.cumsum(rng.choice([1, 1, 1, 1, 2, 5], size=n)) - 1
    t = grid[np.minimum(idx, grid.size - 1)].copy()
    for k in rng.choice(n, size=n // 10, replace=False):
        t[k] = t[max(0, k - int(rng.integers(0, 4)))] + int(rng.choice([0, 0, 1, -7, 333]))
    return t


@pytest.mark.parametrize('name', SPECS)
def test_check_stamps_is_feed_one_by_one(name):
    spec = SPECS[name]
    rng = np.random.default_rng(17)
    for n in (0, 1, 2, 3, 50, 2000):
        for _ in range(5):
            t = _messy(spec, rng, n)
            assert check_stamps(spec, t).as_dict() == _fed(spec, t).as_dict(), (name, n, t[:40])


def test_check_stamps_counts_a_known_sequence():
    # oracle by hand: 10 ms grid, a hole of 2 after 10 ms, a repeat, a step back, one off grid
    log = TOPICS['/ssm/controller/log']
    g = check_stamps(log, [0, 10_000_000, 40_000_000, 40_000_000, 35_000_000, 45_000_001,
                           50_000_000])
    assert (g.count, g.missing, g.gaps, g.out_of_order, g.off_grid) == (7, 2, 1, 2, 1)
    assert g.holes == [(10_000_000, 40_000_000)] and g.last_ns == 50_000_000
