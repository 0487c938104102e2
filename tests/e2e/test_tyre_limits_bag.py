"""End to end, both tyre models: the bag's tyre_state carries loads and friction limits, and
every recorded lateral force is within its axle's limit (issue 14). One second of the
high-speed run: the first curve entry, with the paper model's drift and slip."""
from __future__ import annotations

import numpy as np
import pytest

from graph_runner import run_launcher
from ssm_bag import named_scalars, open_bag

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # records runs of the whole graph

M_G = 1.378 * 9.80665


@pytest.mark.parametrize('scenario', ['high_speed', 'high_speed_physical'])
def test_recorded_lateral_forces_within_the_recorded_limits(tmp_path, scenario):
    out = tmp_path / scenario
    res = run_launcher(['--scenario', scenario, '--duration', '1.0', '--out', str(out),
                        '--no-analysis'])
    assert res.returncode == 0, res.stderr[-3000:]
    tyre = named_scalars(open_bag(out / 'bag'), '/ssm/vehicle/tyre_state')
    assert len(tyre['t_ns']) == 1000                        # t = 0 .. 999 ms
    for axle in ('front', 'rear'):
        force, limit = np.abs(tyre[f'{axle}_lateral_force']), tyre[f'{axle}_friction_limit']
        assert np.all(np.isfinite(limit)) and np.all(limit > 0.0)
        if scenario == 'high_speed' and axle == 'rear':
            # case 1: the trigger fires at the start of the first substep above 0.9 W_r, so
            # a recorded step may exceed it by the growth within one 0.1 ms substep
            assert np.all(force <= limit * 1.01)
            assert np.any(tyre['friction_case'] == 3)
        else:
            assert np.all(force <= limit * (1 + 1e-12))
    total = tyre['front_normal_load'] + tyre['rear_normal_load']
    if scenario == 'high_speed':
        assert np.all(total == 9.02 + 4.49)                 # Table 1, constant
    else:
        assert np.allclose(total, M_G, rtol=1e-12)          # m g, transferred between axles
        assert np.ptp(tyre['rear_normal_load']) > 0.1
