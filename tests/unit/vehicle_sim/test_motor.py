"""DC drive motor (eq. 12 corrected) and the stop brake."""
from __future__ import annotations

import math

import pytest

from ssm_vehicle_sim.core.motor import DriveTrain
from ssm_vehicle_sim.core.params import MotorParams
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import params, run

R_TIRE, W_R = 0.0295, 4.49


def test_corrected_equation_12():
    m = MotorParams()
    d = DriveTrain(m, R_TIRE, W_R)
    for v, drive in ((0.0, 1.0), (1.0, 1.0), (2.0, 0.5), (3.0, 1.0)):
        n = 60.0 * v * m.gear_ratio / (2 * math.pi * R_TIRE)          # rpm
        expected = (m.gear_ratio / R_TIRE) * m.stall_torque * (m.drive_duty * drive - n / m.no_load_speed)
        assert d.force(v, drive) == pytest.approx(expected, rel=1e-12, abs=1e-12)
        assert d.motor_rpm(v) == pytest.approx(n, rel=1e-12)


def test_stall_force_and_no_load_speed():
    m = MotorParams()
    d = DriveTrain(m, R_TIRE, W_R)
    assert d.force(0.0, 1.0) == pytest.approx(m.gear_ratio * m.stall_torque / R_TIRE, rel=1e-12)
    assert d.top_speed(1.0) == pytest.approx(2.2, abs=1e-3)          # the paper's maximum speed
    assert d.force(d.top_speed(1.0), 1.0) == pytest.approx(0.0, abs=1e-12)
    assert d.force(d.top_speed(0.45), 0.45) == pytest.approx(0.0, abs=1e-12)
    assert d.force(2.5, 1.0) < 0.0                                   # electrical braking


def test_duty_scales_the_command():
    d = DriveTrain(MotorParams(drive_duty=0.5), R_TIRE, W_R)
    assert d.top_speed(1.0) == pytest.approx(0.5 * 2.2, abs=1e-3)


def test_brake_opposes_motion_and_is_regular_at_rest():
    m = MotorParams()
    d = DriveTrain(m, R_TIRE, W_R)
    assert d.force(1.0, 0.0) == pytest.approx(-m.brake_mu * W_R, rel=1e-3)
    assert d.force(-1.0, 0.0) == pytest.approx(m.brake_mu * W_R, rel=1e-3)
    assert d.force(0.0, 0.0) == 0.0


def test_drive_command_zero_stops_the_car_and_reports_drive_disabled():
    plant = Plant(params({'initial.speed': 2.0}))
    outs = run(plant, 1500, Command(0.0, 0.0, 0.0))
    assert outs[0].drive_enabled == 1          # before the first command: drive 1
    assert all(o.drive_enabled == 0 for o in outs[1:])
    assert outs[-1].front_axle_speed < 0.01
    assert all(o.drive_force <= 0.0 for o in outs[1:])
    speeds = [o.v_forward for o in outs]
    assert all(b <= a + 1e-12 for a, b in zip(speeds, speeds[1:]))   # no reversing
    # 2 m/s against brake_mu x W_r: stops after about v m / (mu W_r) = 1.23 s
    stop = next(i for i, v in enumerate(speeds) if v < 0.05)
    assert stop == pytest.approx(1000 * 2.0 * 1.378 / (0.5 * W_R), rel=0.05)
