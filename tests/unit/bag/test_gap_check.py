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


def _reference(spec, stamps):
    """The gap statistics by their definition, one comparison of grid indices per stamp
    (no shortcut): (count, missing, gaps, out_of_order, off_grid, last)."""
    def index(t):
        if spec.grid == 'mocap':
            n = (t * 240 + 500_000_000) // 1_000_000_000
            return n if mocap_stamp(n) == t else None
        return t // spec.period_ns if t % spec.period_ns == 0 else None
    count = missing = gaps = behind = off = 0
    last = None
    for t in (int(x) for x in stamps):
        count += 1
        if last is None:
            last = t
            off += spec.grid != 'none' and index(t) is None
            continue
        if t < last or (t == last and spec.grid != 'none'):
            behind += 1
            continue
        prev, last = last, t
        if spec.grid == 'none':
            continue
        i, j = index(prev), index(t)
        if j is None:
            off += 1
        elif i is not None and j - i > 1:
            missing += j - i - 1
            gaps += 1
    return count, missing, gaps, behind, off, last


@pytest.mark.parametrize('name', SPECS)
def test_feed_follows_the_definition(name):
    # feed's fast path (the next grid point) must not change a single figure
    spec = SPECS[name]
    rng = np.random.default_rng(5)
    for n in (1, 2, 50, 3000):
        for _ in range(4):
            t = _messy(spec, rng, n)
            g = _fed(spec, t)
            assert (g.count, g.missing, g.gaps, g.out_of_order, g.off_grid, g.last_ns) == \
                _reference(spec, t), (name, n)


@pytest.mark.parametrize('name', SPECS)
def test_feed_after_check_stamps_continues_the_sequence(name):
    spec = SPECS[name]
    rng = np.random.default_rng(11)
    for _ in range(10):
        t = _messy(spec, rng, 400)
        g = check_stamps(spec, t[:200])
        for x in t[200:]:
            g.feed(int(x))
        assert g.as_dict() == _fed(spec, t).as_dict()
