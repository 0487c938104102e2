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


def test_front_steering_graph_equals_headless_and_the_bag_carries_front_steer(tmp_path):
    """The reverse-phase four-wheel-steer SSM (front servo in use): graph and headless loop
    agree bit for bit; joint_states has front_steer, the command a front_steer target, and
    the front angle is +1/2, the rear -1/2 of the arm (as measured, after the servos' lag)."""
    import numpy as np
    from ssm_bag import joint_states, named_scalars, open_bag
    duration = 1.5
    out = tmp_path / 'run'
    res = run_launcher(['--scenario', 'four_wheel_reverse', '--duration', str(duration),
                        '--out', str(out), '--no-analysis'])
    assert res.returncode == 0, res.stderr[-3000:]
    ros = headless.bag_odometry(out / 'bag')
    core = headless.run('four_wheel_reverse', duration=duration).odom
    assert len(ros) == len(core) and all(_bits(a) == _bits(b) for a, b in zip(ros, core))
    bag = open_bag(out / 'bag')
    js = joint_states(bag)
    assert set(js.position) == {'camera_arm', 'rear_steer', 'front_steer'}
    front, rear = js.position['front_steer'], js.position['rear_steer']
    assert np.max(np.abs(front)) > 0.1                       # the car steers at the front
    np.testing.assert_allclose(front, -rear, atol=1e-12)     # twin servos, opposite targets
    cmd = named_scalars(bag, '/ssm/controller/command')
    assert np.array_equal(cmd['t_ns'], js.t_ns)             # each command answers its frame
    np.testing.assert_array_equal(cmd['front_steer'], 0.5 * js.position['camera_arm'])
    np.testing.assert_array_equal(cmd['rear_steer'], -0.5 * js.position['camera_arm'])
