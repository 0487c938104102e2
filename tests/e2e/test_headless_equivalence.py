"""End to end: the headless core loop and the ROS graph (lockstep) agree bit for bit."""
from __future__ import annotations

import struct

import pytest

from graph_runner import run_launcher
from ssm_bringup import headless

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

FIELDS = ('t', 'x', 'y', 'qx', 'qy', 'qz', 'qw', 'v_forward', 'v_left', 'omega')


def _bits(row):
    """The exact bit pattern of an odometry row (so -0.0 != 0.0 and NaN == NaN)."""
    return (row[0],) + tuple(struct.pack('<d', v) for v in row[1:])


@pytest.mark.parametrize('scenario,seed', [('high_speed', 5)])
def test_headless_odometry_is_bit_identical_to_the_bag(tmp_path, scenario, seed):
    duration = 1.5
    out = tmp_path / 'run'
    res = run_launcher(['--scenario', scenario, '--duration', str(duration), '--seed', str(seed),
                        '--out', str(out), '--no-analysis'])
    assert res.returncode == 0, res.stderr[-3000:]
    ros = headless.bag_odometry(out / 'bag')
    core = headless.run(scenario, duration=duration, seed=seed).odom
    assert len(ros) == len(core) == int(duration * 1000)
    for i, (a, b) in enumerate(zip(ros, core)):
        if _bits(a) != _bits(b):
            diff = [f'{n}: bag {x!r} headless {y!r}' for n, x, y in zip(FIELDS, a, b) if x != y]
            pytest.fail(f'odometry {i} (t = {a[0]} ns) differs: ' + '; '.join(diff))
