"""Servos (lag, rate and angle limits), dead time, encoder quantisation."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.actuators import CameraArm, DeadTimeLine, LaggedServo, RearSteering, quantise
from ssm_vehicle_sim.core.errors import SimError
from ssm_vehicle_sim.core.params import ArmServoParams, SteerServoParams
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import params

DT = 1e-4


def test_lag_is_the_exact_exponential():
    servo = LaggedServo(0.02, 1e6, 1.0, DT)
    servo.set_target(0.5)
    for n in range(1, 201):
        servo.advance()
        assert servo.angle == pytest.approx(0.5 * (1 - math.exp(-n * DT / 0.02)), rel=1e-12)


def test_rate_limit_and_angle_limit():
    servo = LaggedServo(0.0, 10.0, 0.6, DT)
    servo.set_target(2.0)                        # clamped to 0.6
    assert servo.target == 0.6
    servo.advance()
    assert servo.angle == pytest.approx(10.0 * DT, rel=1e-12)
    assert servo.rate == pytest.approx(10.0, rel=1e-9)
    for _ in range(1000):
        servo.advance()
    assert servo.angle == 0.6 and servo.rate == 0.0


def test_no_lag_no_rate_limit_reaches_target_in_one_substep():
    servo = LaggedServo(0.0, 1e6, 1.0, DT)
    servo.set_target(-0.3)
    servo.advance()
    assert servo.angle == -0.3


def test_dead_time_line_delays_by_exact_nanoseconds():
    line = DeadTimeLine(4_000_000, 0.0)
    line.push(1_000_000, 0.2)
    line.push(2_000_000, 0.3)
    assert line.value_at(4_999_999) == 0.0
    assert line.value_at(5_000_000) == 0.2
    assert line.value_at(5_999_999) == 0.2
    assert line.value_at(6_000_000) == 0.3
    assert len(line) == 0
    with pytest.raises(SimError):
        DeadTimeLine(-1, 0.0)


def test_steering_dead_time_in_the_plant():
    """A target commanded at step 10 reaches the steering exactly dead_time later."""
    p = params({'steer_servo.dead_time': 0.004, 'steer_servo.time_constant': 0.0,
                'steer_servo.rate_limit': 1e6})
    plant = Plant(p)
    angles = []
    for k in range(30):
        plant.step(Command(0.0, -0.3 if k >= 10 else 0.0, 1.0))
        angles.append(plant.output().steer_angle)
    # angles[k] is the state at (k + 1) ms; the target given at 10 ms acts from 14 ms on
    assert angles[12] == 0.0     # 13 ms
    assert angles[13] == 0.0     # 14 ms: not yet moved
    assert angles[14] == -0.3    # 15 ms: moved (ideal servo) in the substep from 14 ms
    assert plant.steering.line.delay_ns == 4_000_000


def test_encoder_quantises_the_arm_angle():
    arm = CameraArm(ArmServoParams(encoder_counts=1000, time_constant=0.0, rate_limit=1e6), DT)
    arm.command(0.01)
    arm.advance()
    q = 2 * math.pi / 1000
    assert arm.angle == 0.01
    assert arm.measured_angle == pytest.approx(round(0.01 / q) * q, abs=1e-15)
    assert abs(arm.measured_angle - arm.angle) <= q / 2
    assert quantise(-0.01, q) == pytest.approx(-quantise(0.01, q), abs=1e-15)
    assert quantise(0.123, 0.0) == 0.123


def test_steering_measurement_true_or_quantised():
    exact = RearSteering(SteerServoParams(), DT, angle=0.1234)
    assert exact.measured_angle == 0.1234
    coarse = RearSteering(SteerServoParams(sensor_resolution=0.01), DT, angle=0.1234)
    assert coarse.measured_angle == pytest.approx(0.12, abs=1e-12)


def test_plant_reports_measured_and_true_arm_angles():
    plant = Plant(params({'arm_servo.encoder_counts': 360}))
    for _ in range(200):
        plant.step(Command(0.2, 0.0, 1.0))
    out = plant.output()
    q = 2 * math.pi / 360
    assert out.arm_angle_true == pytest.approx(0.2, abs=1e-6)
    assert out.arm_angle == pytest.approx(round(out.arm_angle_true / q) * q, abs=1e-12)
    assert out.arm_angle != out.arm_angle_true


def test_rear_steering_moves_in_the_first_substep_after_the_dead_time():
    steer = RearSteering(SteerServoParams(dead_time=0.0042, time_constant=0.0, rate_limit=1e6), DT)
    steer.command(10_000_000, 0.25)
    moved = None
    for n in range(200):
        t = 10_000_000 + n * 100_000
        steer.advance(t)
        if steer.angle != 0.0 and moved is None:
            moved = t
    assert moved == 14_200_000
