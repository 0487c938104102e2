"""Drive force on the rear axle: linear DC motor through a gear (eq. 12 corrected), and a brake.

Eq. (12) as corrected in NOTES.md, with the PWM duty scaling the supply::

    n       = 60 V_drive n_d / (2 pi r_tire)                 motor speed [rpm]
    F_drive = (n_d / r_tire) T_m (duty_eff - n / N_f)        [N]
    duty_eff = motor.drive_duty x drive command              (command in [0, 1])

``V_drive`` is the rear-axle velocity along the rear wheel heading. At ``duty_eff = 1`` the
force vanishes at ``V_drive = N_f 2 pi r_tire / (60 n_d)`` (2.2 m/s with the defaults) and
is ``n_d T_m / r_tire`` at stall. Above the no-load speed for the duty the force is negative:
the H-bridge driven motor brakes electrically, as a linear DC motor does.

Drive command 0 means "stop" (the controller lost the tape or the run ends): the motor is
switched off and a Coulomb brake ``brake_mu x W_r`` acts against ``V_drive``, regularised as
``V / sqrt(V^2 + eps^2)`` so a stopped car stays smooth.
"""
from __future__ import annotations

import math

from ssm_vehicle_sim.core.params import MotorParams


class DriveTrain:
    """Longitudinal force of the rear axle from the drive command.

    Args:
        motor: the ``motor`` parameter group.
        tyre_radius: r_tire [m].
        rear_load: W_r [N], for the brake.
    """

    def __init__(self, motor: MotorParams, tyre_radius: float, rear_load: float) -> None:
        self.duty = motor.drive_duty
        self.stall_force = motor.gear_ratio * motor.stall_torque / tyre_radius
        self.rpm_per_speed = 60.0 * motor.gear_ratio / (2.0 * math.pi * tyre_radius)
        self.no_load_speed = motor.no_load_speed
        self.brake_force = motor.brake_mu * rear_load
        self.brake_eps2 = motor.brake_speed_epsilon ** 2

    def motor_rpm(self, v_drive: float) -> float:
        """Motor speed n [rpm] at rear-axle speed ``v_drive`` [m/s] along the wheel heading."""
        return v_drive * self.rpm_per_speed

    def top_speed(self, drive: float) -> float:
        """Rear-axle speed where the drive force vanishes at command ``drive`` [m/s]."""
        return self.duty * drive * self.no_load_speed / self.rpm_per_speed

    def force(self, v_drive: float, drive: float) -> float:
        """Force along the rear wheel heading [N] at ``v_drive`` [m/s] and command ``drive``."""
        if drive > 0.0:
            n = v_drive * self.rpm_per_speed
            return self.stall_force * (self.duty * drive - n / self.no_load_speed)
        return -self.brake_force * v_drive / math.sqrt(v_drive * v_drive + self.brake_eps2)
