"""Equations of motion: corrected eqs. (4)-(6), straight running, steady cornering."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ssm_vehicle_sim.core.dynamics import Inputs, VehicleDynamics
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import WHEELBASE, on_circle, params, run

STATES = [
    (0.1, -0.2, 0.3, 1.4, 0.35, 1.7),
    (-0.5, 0.4, 2.8, -1.1, 0.6, -2.3),
    (0.0, 0.0, -1.2, 0.2, -1.9, 4.0),
]


@pytest.mark.parametrize('state', STATES)
@pytest.mark.parametrize('delta', [0.0, -0.42, 0.25])
def test_accelerations_are_the_corrected_printed_equations(state, delta):
    """Eqs. (4)-(6) with F_f = 0, delta_f = 0 and the NOTES.md corrections, term by term."""
    p = params({'friction.speed_epsilon': 1e-5})
    dyn = VehicleDynamics(p)
    d_r = 0.81 * p.vehicle.rear_load
    inp = Inputs(math.cos(delta), math.sin(delta), 0.8, 0.72, 0.54, d_r)
    e = dyn.evaluate(state, inp)
    _, _, th, xd, yd, wd = state
    m, inertia, lf, lr = p.vehicle.mass, p.vehicle.yaw_inertia, p.vehicle.l_f, p.vehicle.l_r
    u_f, u_r, f_r = e.front_lateral, e.rear_lateral, e.drive_force
    big_e = math.sqrt(xd ** 2 + yd ** 2 + lr ** 2 * wd ** 2 + 2 * lr * xd * wd * math.sin(th)
                      - 2 * lr * yd * wd * math.cos(th))
    xdd = (-u_f * math.sin(th) - u_r * math.sin(th + delta) + f_r * math.cos(th + delta)
           - d_r * (xd + lr * wd * math.sin(th)) / big_e) / m
    ydd = (u_f * math.cos(th) + u_r * math.cos(th + delta) + f_r * math.sin(th + delta)
           + d_r * (lr * wd * math.cos(th) - yd) / big_e) / m
    thdd = (lf * u_f - lr * (f_r * math.sin(delta) + u_r * math.cos(delta))
            - lr * d_r * (lr * wd + xd * math.sin(th) - yd * math.cos(th)) / big_e) / inertia
    assert e.ax == pytest.approx(xdd, rel=1e-6, abs=1e-9)
    assert e.ay == pytest.approx(ydd, rel=1e-6, abs=1e-9)
    assert e.alpha == pytest.approx(thdd, rel=1e-6, abs=1e-9)
    assert e.rear_axle_speed == pytest.approx(big_e, rel=1e-12)
    assert e.rear_friction == pytest.approx(d_r, rel=1e-6)


@pytest.mark.parametrize('state', STATES)
def test_slip_angles_follow_the_axle_velocities(state):
    p = params()
    dyn = VehicleDynamics(p)
    delta = -0.3
    e = dyn.evaluate(state, Inputs(math.cos(delta), math.sin(delta), 1.0, 0.9, 1.0, 0.0))
    _, _, th, vx, vy, w = state
    lf, lr = p.vehicle.l_f, p.vehicle.l_r
    a1, a2 = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    vp = np.array([vx, vy]) + w * lf * a2
    vq = np.array([vx, vy]) - w * lr * a2
    n_long = np.array([math.cos(th + delta), math.sin(th + delta)])
    n_lat = np.array([-math.sin(th + delta), math.cos(th + delta)])
    assert e.front_slip == pytest.approx(math.atan2(vp @ a2, max(abs(vp @ a1), 0.05)), abs=1e-12)
    assert e.rear_slip == pytest.approx(math.atan2(vq @ n_lat, max(abs(vq @ n_long), 0.05)), abs=1e-12)
    assert e.rear_drive_speed == pytest.approx(vq @ n_long, abs=1e-12)
    # the cornering forces oppose the slip angles
    assert e.front_lateral * e.front_slip <= 0.0
    assert e.rear_lateral * e.rear_slip <= 0.0


def test_stopped_car_is_regular():
    dyn = VehicleDynamics(params())
    e = dyn.evaluate((0.0, 0.0, 0.4, 0.0, 0.0, 0.0), Inputs(1.0, 0.0, 0.0, 0.9, 1.0, 3.6))
    assert all(math.isfinite(v) for v in e)
    assert (e.ax, e.ay, e.alpha) == (0.0, 0.0, 0.0)


def test_straight_line_keeps_heading_and_lane_and_reaches_motor_top_speed():
    """Test 1: no steer; speed follows m dV/dt = F_stall (duty - V / V_noload) exactly."""
    theta0, v0, duty = 0.7, 2.0, 0.5
    p = params({'initial.theta': theta0, 'initial.speed': v0, 'initial.x': 0.0, 'initial.y': 0.0,
                'motor.drive_duty': duty})
    plant = Plant(p)
    outs = run(plant, 4000, Command(0.0, 0.0, 1.0))
    m = p.motor
    v_noload = m.no_load_speed * 2 * math.pi * p.vehicle.tyre_radius / (60 * m.gear_ratio)
    assert v_noload == pytest.approx(2.2, abs=1e-3)
    v_top = duty * v_noload
    assert p.top_speed() == pytest.approx(v_top, rel=1e-12)
    tau = p.vehicle.mass * v_noload / (m.gear_ratio * m.stall_torque / p.vehicle.tyre_radius)
    c, s = math.cos(theta0), math.sin(theta0)
    for o in outs:
        assert o.theta == pytest.approx(theta0, abs=1e-12)
        assert abs(o.omega) < 1e-12
        assert abs(-o.x * s + o.y * c) < 1e-9          # lateral position
        t = o.t_ns * 1e-9
        assert o.v_forward == pytest.approx(v_top + (v0 - v_top) * math.exp(-t / tau), abs=1e-9)
    last = outs[-1]
    assert abs(last.v_forward - v_top) < 0.01 * (v0 - v_top)   # 4 s = 5 tau: within 1 %
    assert abs(last.front_slip) < 1e-12 and abs(last.rear_slip) < 1e-12


def test_rolling_resistance_lowers_the_top_speed():
    p = params({'vehicle.rolling_resistance': 0.02, 'motor.drive_duty': 0.5, 'initial.speed': 0.95})
    outs = run(Plant(p), 4000, None, record=False)
    f_roll = 0.02 * (p.vehicle.front_load + p.vehicle.rear_load)
    k = p.motor.gear_ratio * p.motor.stall_torque / p.vehicle.tyre_radius
    expected = p.top_speed() * (1.0 - f_roll / (k * 0.5))
    assert outs[-1].v_forward == pytest.approx(expected, abs=2e-3)


def test_steady_cornering_front_on_radius_rear_outside():
    """Test 4: rear steer held at atan(L/R) = 24.2 deg, 0.3 m/s: front axle on R = 0.5 m, rear
    axle on sqrt(R^2 + L^2) = 0.548 m, within 2 mm (circle centre fitted)."""
    radius, speed = 0.5, 0.3
    delta = -math.atan(WHEELBASE / radius)
    assert math.degrees(-delta) == pytest.approx(24.2, abs=0.05)
    p = params({**on_circle(speed, radius),
                'motor.drive_duty': speed / radius * math.hypot(radius, WHEELBASE) / 2.2003})
    outs = run(Plant(p), 3000, Command(0.0, delta, 1.0))[1000:]     # after the transient
    front = np.array([(o.front_x, o.front_y) for o in outs])
    rear = np.array([(o.rear_x, o.rear_y) for o in outs])
    a = np.c_[2 * front, np.ones(len(front))]
    cx, cy, _ = np.linalg.lstsq(a, (front ** 2).sum(axis=1), rcond=None)[0]
    r_front = np.hypot(front[:, 0] - cx, front[:, 1] - cy)
    r_rear = np.hypot(rear[:, 0] - cx, rear[:, 1] - cy)
    assert np.all(np.abs(r_front - radius) < 0.002)
    assert np.all(np.abs(r_rear - math.hypot(radius, WHEELBASE)) < 0.002)
    assert math.hypot(radius, WHEELBASE) == pytest.approx(0.548, abs=5e-4)
    # and it really went round (2 s at 0.6 rad/s), at low speed, without sliding
    assert outs[-1].theta - outs[0].theta > 1.1
    assert all(o.friction_case == 1 for o in outs)
    assert all(abs(o.front_axle_speed - speed) < 0.01 for o in outs)
