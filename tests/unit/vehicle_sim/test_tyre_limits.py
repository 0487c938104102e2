"""Over the high-speed run (ideal SSM, two laps), both tyre models: every axle's lateral force
within the friction limit the model reports for that instant (issue 14)."""
from __future__ import annotations

import numpy as np
import pytest

from ssm_vehicle_sim.core.friction import GRIP
from ssm_vehicle_sim.core.loads import STANDARD_GRAVITY

from . import ideal_ssm

W_F, W_R = 9.02, 4.49


@pytest.fixture(scope='module')
def paper():
    trace, _ = ideal_ssm.run(ideal_ssm.scenario_params('high_speed'), 5.2)
    return trace


@pytest.fixture(scope='module')
def physical():
    trace, _ = ideal_ssm.run(ideal_ssm.scenario_params('high_speed_physical'), 5.2)
    return trace


def test_paper_model_forces_within_its_limits(paper):
    t = paper
    assert np.any(t.case == 3)                              # the run drifts and slips
    assert np.all(t.front_load == W_F) and np.all(t.rear_load == W_R)
    # front: the paper gives no Coulomb limit; its largest force is the curve's at 30 deg
    assert np.all(np.abs(t.front_lateral) <= t.front_limit)
    # rear, cases 2/3: the case's mu_f times the curve's largest force, by construction
    sliding = t.case != GRIP
    assert np.all(np.abs(t.rear_lateral[sliding]) <= t.rear_limit[sliding])
    # rear, case 1: the trigger force 0.9 W_r. The trigger is checked at the start of each
    # 0.1 ms substep, so at t_k the force may exceed it by its growth within one substep
    grip = ~sliding
    assert np.all(t.rear_limit[grip] == pytest.approx(0.9 * W_R))
    assert np.max(np.abs(t.rear_lateral[grip]) / t.rear_limit[grip]) < 1.01
    # problem 1 of issue 14: after a slip the rear axle gave up to 2 W_r in case 1
    assert np.max(np.abs(t.rear_lateral[grip])) < 0.91 * W_R


def test_physical_model_forces_within_the_friction_circle(physical):
    t = physical
    assert np.all(np.abs(t.front_lateral) <= t.front_limit * (1 + 1e-12))
    assert np.all(np.abs(t.rear_lateral) <= t.rear_limit * (1 + 1e-12))
    # loads follow the transfer and add up to m g; the limits are mu times the load
    total = t.front_load + t.rear_load
    assert np.allclose(total, 1.378 * STANDARD_GRAVITY, rtol=1e-12)
    assert np.ptp(t.front_load) > 0.3                       # driving and cornering move load
    assert np.allclose(t.front_limit / t.front_load, t.front_limit[0] / t.front_load[0])
    # with mu = 2.01 from the curves, 2 m/s on R = 0.5 m (0.8 g) stays below the limits
    assert np.all(t.case == 1)
    assert 0.3 < np.max(np.abs(t.rear_lateral) / t.rear_limit) < 0.8
