"""tyre.model physical: relaxation, friction circle, limit cornering and understeer gradient
against analytic oracles (docs/PHYSICS.md section 10)."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.loads import STANDARD_GRAVITY, static_axle_loads
from ssm_vehicle_sim.core.physical import PhysicalBody
from ssm_vehicle_sim.core.plant import Command, Plant
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD, TyreCurve

from .helpers import IDEAL_SERVOS, params

PHYSICAL = {'tyre.model': 'physical'}


def test_mu_is_the_curves_own_peak_over_the_measuring_load():
    body = PhysicalBody(params(PHYSICAL), (0.0, 0.0, 0.0, 1.0, 0.0, 0.0))
    # eq. (8) at 30 deg minus its offset, per 3.63 N; eq. (9) per 4.12 N
    u1 = -2.146e-5 * 30**4 + 1.824e-3 * 30**3 - 5.923e-2 * 30**2 + 0.958 * 30
    u2 = -2.542e-5 * 30**4 + 2.183e-3 * 30**3 - 7.066e-2 * 30**2 + 1.118 * 30
    assert body.front_mu == pytest.approx(u1 / 3.63, rel=1e-12)    # 2.011
    assert body.rear_mu == pytest.approx(u2 / 4.12, rel=1e-12)     # 2.014


@pytest.mark.parametrize('speed', [1.0, 2.0])
def test_relaxation_is_first_order_with_time_constant_sigma_over_v(speed):
    """A slip-angle step with the body held (as on a tyre test rig: every substep starts
    from the same body state): the lateral force follows F_ss (1 - exp(-t v / sigma)).
    Short substeps (10 us): within a substep's RK4 stages the body does move (3 m/s^2
    sideways), which bends the slip angle by 0.05 % of itself per 10 us."""
    sigma, beta = 0.03, math.radians(2.0)
    p = params({**PHYSICAL, 'tyre.relaxation_length': sigma, 'initial.drive': 0.0,
                'motor.brake_mu': 0.0})
    state = (0.0, 0.0, 0.0, speed, speed * math.tan(beta), 0.0)
    body = PhysicalBody(p, state)
    body.lateral = (0.0, 0.0)                                  # the step: no force at t = 0
    wf0, _ = static_axle_loads(1.378, 0.075, 0.15)
    f_ss = -wf0 * TyreCurve(p.tyre.front_coefficients, 30.0).static_force(2.0) / 3.63
    tau, h = sigma / speed, 1e-5
    worst = 0.0
    for k in range(1, int(5 * tau / h)):
        body.substep(state, 1.0, 0.0, 0.0, 0, h)               # the body does not move
        expected = 1.0 - math.exp(-k * h / tau)
        worst = max(worst, abs(body.lateral[0] / f_ss - expected))
    assert worst < 1e-3


def test_friction_circle_bounds_lateral_and_drive_together():
    """Rear axle at full drive and 40 deg slip: the demand (saturated curve + stall force)
    is outside the circle; the delivered force lies on it, in the demand's direction."""
    p = params(PHYSICAL)
    b = math.radians(40.0)
    state = (0.0, 0.0, 0.0, 0.3 * math.cos(b), -0.3 * math.sin(b), 0.0)
    body = PhysicalBody(p, state)
    e = body.evaluate(state, 1.0, 0.0, 1.0)
    demand_lat, demand_long = body.lateral[1], body.drivetrain.force(e.rear_drive_speed, 1.0)
    assert math.hypot(demand_lat, demand_long) > 1.05 * e.rear_limit
    assert math.hypot(e.rear_lateral, e.drive_force) == pytest.approx(e.rear_limit, rel=1e-12)
    assert e.rear_lateral / e.drive_force == pytest.approx(demand_lat / demand_long, rel=1e-12)
    assert e.rear_sliding and abs(e.front_lateral) <= e.front_limit


def test_shrinking_circle_reaches_mu_g():
    """Constant speed 6 m/s (the harness tows the car: after each step it rescales the CG
    velocity to 6 m/s, and the tyres carry no drive or brake), steering ramped at
    -0.1 rad/s: the lateral acceleration in vehicle axes grows until both axles are at their
    limits; the largest value is mu g (mu the load-weighted peak, 2.012). H = 0: with the
    CG height the steered rear's longitudinal force moves load off the front, which then
    limits first (0.95 mu g at 10 m/s, docs/PHYSICS.md section 10)."""
    v0 = 6.0
    p = params({**PHYSICAL, **IDEAL_SERVOS, 'initial.speed': v0, 'initial.drive': 0.0,
                'motor.brake_mu': 0.0, 'vehicle.cg_height': 0.0})
    plant = Plant(p)
    best = 0.0
    for k in range(2500):
        plant.step(Command(0.0, -0.1 * k * 1e-3, 0.0))
        x, y, th, vx, vy, w = plant.state
        tow = v0 / math.hypot(vx, vy)
        plant.state = (x, y, th, vx * tow, vy * tow, w)
        delta = plant.steering.angle
        e = plant.physical.evaluate(plant.state, math.cos(delta), math.sin(delta), 0.0)
        best = max(best, abs(-e.ax * math.sin(th) + e.ay * math.cos(th)))
    body = plant.physical
    wf0, wr0 = body.static_front, body.static_rear
    mu = (body.front_mu * wf0 + body.rear_mu * wr0) / (wf0 + wr0)
    assert best == pytest.approx(mu * STANDARD_GRAVITY, rel=0.02)
    assert best <= mu * STANDARD_GRAVITY * 1.0001             # never beyond the friction limit


def test_understeer_gradient_matches_the_hand_formula():
    """Linear curves (slope only), no load transfer, a softer front (measured at 6 N):
    steady turn at constant rear steering, -delta_r = L/R + K a_y with
    K = (m/L)(l_r/C_f - l_f/C_r), C = W_static x slope / W_meas [N/rad]."""
    front_slope, rear_slope = 0.958, 1.118                     # N/deg per tyre
    p = params({**PHYSICAL, **IDEAL_SERVOS, 'vehicle.cg_height': 0.0,
                'tyre.front_coefficients': (0.0, 0.0, 0.0, front_slope, 0.0),
                'tyre.rear_coefficients': (0.0, 0.0, 0.0, rear_slope, 0.0),
                'tyre.front_measuring_load': 6.0})
    m, lf, lr = 1.378, 0.075, 0.15
    wf0, wr0 = static_axle_loads(m, lf, lr)
    c_f = wf0 * front_slope * DEG_PER_RAD / 6.0
    c_r = wr0 * rear_slope * DEG_PER_RAD / 4.12
    k_hand = m / (lf + lr) * (lr / c_f - lf / c_r)             # 4.6e-3 rad/(m/s^2)
    for delta in (-0.02, -0.03):
        plant = Plant(p)
        for _ in range(6000):
            plant.step(Command(0.0, delta, 1.0))
        _, _, th, vx, vy, w = plant.state
        v = math.hypot(vx, vy)
        a_y = v * w
        k_meas = (-delta - (lf + lr) * w / v) / a_y
        assert k_meas == pytest.approx(k_hand, rel=0.05), (delta, v, w)


def test_two_identical_physical_runs_are_bit_identical():
    p = params({**PHYSICAL, 'initial.speed': 1.5})
    runs = []
    for _ in range(2):
        plant = Plant(p)
        outs = []
        for k in range(400):
            plant.step(Command(0.0, -0.3 if k > 100 else 0.0, 1.0))
            outs.append(plant.output())
        runs.append((outs, plant.physical.lateral))
    assert runs[0] == runs[1]
    assert runs[0][0][-1].friction_case == 1 and runs[0][0][-1].rear_normal_load != 4.49
