"""The front steering servo (issue 15): dead time, lag, rate and angle limits against analytic
values; a car never steered at the front is the paper's car bit for bit; delta_f turns the car
about the centre the no-slip geometry predicts."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.dynamics import Inputs, VehicleDynamics
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import params

DT = 1e-4
SUB = 10


def _front_angles(p, targets):
    """The true front angle after each 1 ms step, commanding ``targets[k]`` at step k."""
    plant = Plant(p)
    out = []
    for target in targets:
        plant.step(Command(0.0, 0.0, 1.0, target))
        out.append(plant.output().front_steer_angle_true)
    return plant, out


def test_dead_time_then_first_order_lag():
    """Target 0.2 rad from step 10 (t = 10 ms): nothing until 10 ms + dead time, then
    a(t) = 0.2 (1 - exp(-(t - t0) / tau)) sampled on the 0.1 ms substep grid (exact step)."""
    p = params({'front_steer_servo.dead_time': 0.004, 'front_steer_servo.time_constant': 0.02,
                'front_steer_servo.rate_limit': 1e6})
    plant, angles = _front_angles(p, [0.0] * 10 + [0.2] * 60)
    assert angles[:14] == [0.0] * 14           # states at 1..14 ms: before 14 ms, no motion
    for k in range(14, 70):                    # state at (k + 1) ms: (k + 1 - 14) ms of lag
        n = (k + 1 - 14) * SUB                 # substeps since the target arrived
        assert angles[k] == pytest.approx(0.2 * (1 - math.exp(-n * DT / 0.02)), rel=1e-12)
    assert plant.front_steering.line.delay_ns == 4_000_000


def test_rate_limit_then_angle_limit():
    """No lag, 5 rad/s: a ramp of 5 rad/s x 1 ms = 5 mrad per step up to max_angle 0.3."""
    p = params({'front_steer_servo.dead_time': 0.0, 'front_steer_servo.time_constant': 0.0,
                'front_steer_servo.rate_limit': 5.0, 'front_steer_servo.max_angle': 0.3})
    plant, angles = _front_angles(p, [1.0] * 80)   # target beyond the limit: clamped to 0.3
    for k in range(59):
        assert angles[k] == pytest.approx(min(0.3, 5.0 * 1e-3 * (k + 1)), abs=1e-12)
    assert angles[-1] == 0.3 and plant.output().front_steer_rate == 0.0
    plant.step(Command(0.0, 0.0, 1.0, -1.0))
    assert plant.output().front_steer_rate == pytest.approx(-5.0, rel=1e-9)


def test_measured_angle_is_quantised():
    p = params({'front_steer_servo.dead_time': 0.0, 'front_steer_servo.time_constant': 0.0,
                'front_steer_servo.rate_limit': 1e6, 'front_steer_servo.sensor_resolution': 0.01})
    plant, _ = _front_angles(p, [0.1234])
    out = plant.output()
    assert out.front_steer_angle_true == 0.1234
    assert out.front_steer_angle == pytest.approx(0.12, abs=1e-12)
    assert out.front_steer_target == 0.1234


def test_front_target_zero_is_the_paper_car_bit_for_bit():
    """An active front servo held at 0 (after a non-zero target, back to 0 with no lag) gives
    the same states as the idle one: cos 0 = 1 and sin 0 = 0 change no product."""
    p = params({'front_steer_servo.dead_time': 0.0, 'front_steer_servo.time_constant': 0.0,
                'front_steer_servo.rate_limit': 1e6})
    idle, active = Plant(p), Plant(p)
    active.front_active = True                   # as after a non-zero target long ago
    for k in range(300):
        steer = -0.3 * math.sin(k * 0.01)
        idle.step(Command(0.1, steer, 1.0))
        active.step(Command(0.1, steer, 1.0, 0.0))
        assert active.output().front_steer_angle_true == 0.0
        assert idle.state == active.state, k
    assert not idle.front_active


@pytest.mark.parametrize('model', ['paper', 'physical'])
def test_front_steering_turns_about_the_no_slip_centre(model):
    """Front wheels at delta_f, rear straight, slowly (0.3 m/s, lateral forces of mN): the turn
    centre lies on the rear axle's line, the rear axle Q runs on R_Q = L / tan(delta_f) and the
    front axle on L / sin(delta_f). Tolerance 2 %: the slip angles that carry the centripetal
    force m v^2 / R (0.25 N at R = 0.5 m) shift the centre by a few mm."""
    delta_f = math.atan(0.225 / 0.5)             # R_Q = 0.5 m
    p = params({'tyre.model': model, 'initial.speed': 0.3, 'motor.drive_duty': 0.14,
                'front_steer_servo.dead_time': 0.0, 'front_steer_servo.time_constant': 0.0,
                'front_steer_servo.rate_limit': 1e6})
    plant = Plant(p)
    rear, front = [], []
    for k in range(12000):
        plant.step(Command(0.0, 0.0, 1.0, delta_f))
        if k >= 4000:
            o = plant.output()
            rear.append((o.rear_x, o.rear_y))
            front.append((o.front_x, o.front_y))

    def radius(points):
        # least-squares circle (Kasa fit): x^2 + y^2 = 2 a x + 2 b y + c
        import numpy as np
        xy = np.array(points)
        a = np.c_[2 * xy, np.ones(len(xy))]
        sol, *_ = np.linalg.lstsq(a, (xy ** 2).sum(axis=1), rcond=None)
        return math.sqrt(sol[2] + sol[0] ** 2 + sol[1] ** 2)

    assert radius(rear) == pytest.approx(0.5, rel=0.02)
    assert radius(front) == pytest.approx(0.225 / math.sin(delta_f), rel=0.02)


def test_derivative_front_force_is_along_the_steered_wheel_axis():
    """A lateral velocity at the front axle only: the front force is U_f n_lat_f, with
    n_lat_f = (-sin(th + df), cos(th + df)); the yaw torque l_f (a1 x U_f n_lat_f) = l_f U_f cos df."""
    dyn = VehicleDynamics(params())
    df = 0.3
    state = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0)     # along +x; the steered front wheel slips
    e = dyn.evaluate(state, Inputs(1.0, 0.0, 0.0, 0.9, 1.0, 0.0, math.cos(df), math.sin(df)))
    u_f = e.front_lateral
    assert e.front_slip == pytest.approx(math.atan2(-math.sin(df), math.cos(df)), abs=1e-12)
    brake_x = e.ax * dyn.mass - (-u_f * math.sin(df))      # the rest is the rear brake along x
    assert e.ay * dyn.mass == pytest.approx(u_f * math.cos(df), rel=1e-12)
    assert abs(brake_x) < 5.0
    assert e.alpha * dyn.inertia == pytest.approx(dyn.l_f * u_f * math.cos(df), rel=1e-12)


@pytest.mark.parametrize('delta_r, delta_f', [(-0.3, 0.0), (-0.2, 0.2), (0.0, 0.35), (-0.4, 0.1)])
def test_ackermann_rear_wheels_point_normal_to_the_common_centre(delta_r, delta_f):
    """tyre.rear_ackermann with front steering: each rear wheel's normal through its contact
    point passes through the centre where the bicycle wheels' normals cross."""
    from ssm_vehicle_sim.core.ackermann import wheel_steer
    L = 0.225
    cy = L / (math.tan(delta_f) - math.tan(delta_r))
    cx = -cy * math.tan(delta_r)               # body frame at Q, x forward, y left
    for y in (0.067, -0.067):
        c, s = wheel_steer(math.cos(delta_r), math.sin(delta_r), y, L, math.tan(delta_f))
        # the normal (-s, c) from (0, y) reaches (cx, cy): cross product zero
        assert (-s) * (cy - y) - c * cx == pytest.approx(0.0, abs=1e-12)
