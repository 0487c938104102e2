"""Normal loads: statics and quasi-static transfer against the hand formulas (core.loads)."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.loads import (STANDARD_GRAVITY, axle_loads, longitudinal_transfer,
                                        static_axle_loads, wheel_loads)
from ssm_vehicle_sim.core.physical import PhysicalBody

from .helpers import params

M, LF, LR, H, L, B = 1.378, 0.075, 0.15, 0.05, 0.225, 0.134


def test_static_loads_add_up_to_the_weight_and_match_table_1():
    wf, wr = static_axle_loads(M, LF, LR)
    assert wf + wr == pytest.approx(M * STANDARD_GRAVITY, rel=1e-12)
    assert wf == pytest.approx(M * 9.80665 * 0.15 / 0.225, rel=1e-12)       # 9.009 N
    assert (wf, wr) == (pytest.approx(9.02, abs=0.015), pytest.approx(4.49, abs=0.015))


def test_longitudinal_transfer_is_force_times_height_over_wheelbase():
    assert longitudinal_transfer(2.0, H, L) == pytest.approx(2.0 * 0.05 / 0.225)
    wf, wr = axle_loads(9.0, 4.5, 2.0, H, L)
    assert (wf, wr) == (pytest.approx(9.0 - 0.4444444), pytest.approx(4.5 + 0.4444444))
    assert axle_loads(9.0, 4.5, -1000.0, H, L) == (pytest.approx(9.0 + 222.222222), 0.0)


def test_lateral_transfer_and_lift_off():
    w = wheel_loads(4.5, 2.0, H, B)
    dw = 2.0 * 0.05 / 0.134                                  # 0.746 N
    assert (w.inner, w.outer, w.lifted) == (pytest.approx(2.25 - dw), pytest.approx(2.25 + dw), False)
    assert w.inner + w.outer == pytest.approx(4.5)
    # lift-off at |F_y| = W b / (2 H): a lateral acceleration of b / (2 H) g = 1.34 g
    edge = 4.5 * B / (2 * H)
    assert not wheel_loads(4.5, 0.999 * edge, H, B).lifted
    assert wheel_loads(4.5, 1.001 * edge, H, B) == (0.0, 4.5, True)


@pytest.mark.parametrize('speed, drive', [(0.5, 1.0), (1.5, 1.0), (1.0, 0.0)])
def test_the_physical_body_transfers_m_ax_h_over_l(speed, drive):
    """Driving (or braking) straight: W_r - W_r0 = m a_x H / L with a_x the body's own
    acceleration (Newton), and the loads still add up to m g."""
    p = params({'tyre.model': 'physical', 'initial.drive': drive})
    state = (0.0, 0.0, 0.3, speed * math.cos(0.3), speed * math.sin(0.3), 0.0)
    body = PhysicalBody(p, state)
    e = body.evaluate(state, 1.0, 0.0, drive)
    a_long = e.ax * math.cos(0.3) + e.ay * math.sin(0.3)
    assert abs(a_long) > 0.5                                  # a real acceleration or braking
    wf0, wr0 = static_axle_loads(M, LF, LR)
    assert e.rear_load - wr0 == pytest.approx(M * a_long * H / L, rel=1e-9)
    assert e.front_load + e.rear_load == pytest.approx(M * STANDARD_GRAVITY, rel=1e-12)
    assert e.front_limit == pytest.approx(body.front_mu * e.front_load)
