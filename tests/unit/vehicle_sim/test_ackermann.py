"""tyre.rear_ackermann: per-wheel rear steering angles and the lateral load transfer they let
act (docs/PHYSICS.md section 10)."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.ackermann import AckermannBody, wheel_steer
from ssm_vehicle_sim.core.physical import PhysicalBody
from ssm_vehicle_sim.core.plant import Command, Plant
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD, TyreCurve

from .helpers import params

ACK = {'tyre.model': 'physical', 'tyre.rear_ackermann': True, 'initial.drive': 0.0,
       'motor.brake_mu': 0.0}
L, LF, LR, B = 0.225, 0.075, 0.15, 0.134


def rolling_about_the_front_axle_line(radius: float, speed: float = 1.0):
    """State of a body turning about C = P + radius a2 (heading 0), front axle at speed."""
    w = speed / radius
    # CG at the origin, P = (lf, 0), C = (lf, radius); v(point) = w z x (point - C)
    vx, vy = w * radius, -w * LF
    return (0.0, 0.0, 0.0, vx, vy, w), -math.atan(L / radius)


def test_wheel_angles_are_ackermann():
    delta = -0.4
    cl, sl = wheel_steer(math.cos(delta), math.sin(delta), B / 2, L)
    cr, sr = wheel_steer(math.cos(delta), math.sin(delta), -B / 2, L)
    radius = -L / math.tan(delta)                       # turn centre left of P
    assert math.atan2(sl, cl) == pytest.approx(-math.atan(L / (radius - B / 2)), abs=1e-12)
    assert math.atan2(sr, cr) == pytest.approx(-math.atan(L / (radius + B / 2)), abs=1e-12)
    assert abs(math.atan2(sl, cl)) > abs(delta) > abs(math.atan2(sr, cr))   # inner turns more


def test_a_car_rolling_about_the_ackermann_centre_has_no_slip_at_any_wheel():
    state, delta = rolling_about_the_front_axle_line(0.6)
    body = AckermannBody(params(ACK), state, delta)
    left, right = body.wheel_slips(state, math.cos(delta), math.sin(delta))
    assert abs(left) < 1e-12 and abs(right) < 1e-12
    e = body.evaluate(state, math.cos(delta), math.sin(delta), 0.0)
    assert abs(e.front_slip) < 1e-12 and abs(e.rear_slip) < 1e-12
    assert max(map(abs, body.lateral)) < 1e-9            # no force without slip
    # the bicycle (both wheels at delta) would slip each wheel by delta - delta_i
    e_bicycle = PhysicalBody(params({**ACK, 'tyre.rear_ackermann': False}), state, delta)
    assert e_bicycle.lateral == pytest.approx((0.0, 0.0), abs=1e-9)  # the axle centre rolls
    cl, sl = wheel_steer(math.cos(delta), math.sin(delta), B / 2, L)
    assert abs(math.atan2(sl, cl) - delta) > 0.02


def _relaxed(p, state, delta, iterations=60):
    """The body with its lateral states at the steady values of ``state`` (the fixed point of
    loads transferred by the forces and forces from the loads)."""
    body = AckermannBody(p, state, delta)
    for _ in range(iterations):
        body.lateral = body.steady_lateral(state, math.cos(delta), math.sin(delta), 0.0)
    return body


def test_lateral_transfer_moves_load_to_the_outer_wheel_and_changes_the_axle_force():
    """A left turn with a sideways slide: W_left = W_r/2 - F_y H / b, W_right = W_r/2 + F_y H / b
    with F_y the rear wheels' lateral force along a2, and each wheel's force -W_i u(beta_i)."""
    state, delta = rolling_about_the_front_axle_line(0.6, 1.5)
    state = state[:4] + (state[4] + 0.08,) + state[5:]   # slide left: every wheel slips
    p = params(ACK)
    body = _relaxed(p, state, delta)
    f_front, f_left, f_right = body.lateral
    (cl, sl), (cr, sr) = (wheel_steer(math.cos(delta), math.sin(delta), y, L) for y in (B / 2, -B / 2))
    f_y = f_left * cl + f_right * cr                      # along a2 (no drive)
    e = body.evaluate(state, math.cos(delta), math.sin(delta), 0.0)
    dw = f_y * 0.05 / B
    curve = TyreCurve(p.tyre.rear_coefficients, 30.0)
    beta_l, beta_r = body.wheel_slips(state, math.cos(delta), math.sin(delta))
    assert f_left == pytest.approx(-(e.rear_load / 2 - dw) * curve.static_force(beta_l * DEG_PER_RAD) / 4.12, rel=1e-9)
    assert f_right == pytest.approx(-(e.rear_load / 2 + dw) * curve.static_force(beta_r * DEG_PER_RAD) / 4.12, rel=1e-9)
    assert abs(dw) > 0.2
    # with H = 0 the same state gives another axle force: the transfer acts through the
    # different slip angles of the two wheels
    flat = _relaxed(params({**ACK, 'vehicle.cg_height': 0.0}), state, delta)
    assert abs((flat.lateral[1] + flat.lateral[2]) - (f_left + f_right)) > 1e-3


def test_the_plant_runs_with_ackermann_and_keeps_forces_within_the_limits():
    p = params({'tyre.model': 'physical', 'tyre.rear_ackermann': True, 'initial.speed': 1.5})
    plant = Plant(p)
    worst = 0.0
    for k in range(1500):
        plant.step(Command(0.0, -0.35 if k > 200 else 0.0, 1.0))
        out = plant.output()
        worst = max(worst, abs(out.rear_lateral_force) / out.rear_friction_limit,
                    abs(out.front_lateral_force) / out.front_friction_limit)
    assert isinstance(plant.physical, AckermannBody) and len(plant.physical.lateral) == 3
    assert 0.1 < worst <= 1.0
