"""Planar rigid-body ("bicycle") equations of motion, eqs. (4)-(6) derived from vectors.

State ``(x, y, theta, vx, vy, omega)``: CG position [m] and heading [rad] in the course frame
(x right, y up, CCW positive) and their rates [m/s], [rad/s]. Body axes
``a1 = (cos th, sin th)``, ``a2 = (-sin th, cos th)``; front axle ``P = CG + l_f a1``, rear axle
``Q = CG - l_r a1``; ``v_P = v + omega l_f a2``, ``v_Q = v - omega l_r a2``.

The front wheels point along ``theta + delta_f`` (0 for the paper's car: a front target of 0
keeps the front servo at exactly 0, and ``cos 0 = 1``, ``sin 0 = 0`` leave every product
unchanged), the rear wheels along ``theta + delta_r``. For an axle with wheel heading ``psi``: ``n_long = (cos psi, sin psi)``,
``n_lat = (-sin psi, cos psi)``, slip angle ``beta = atan2(v.n_lat, max(|v.n_long|, eps))``.

Forces: front cornering ``U_f n_lat_f``; rear drive ``F n_long_r``, rear cornering
``U_r n_lat_r``, rear kinetic friction ``-D_r v_Q / sqrt(|v_Q|^2 + eps^2)``; optional rolling
resistance along each wheel heading. Newton: ``m a = sum f``; Euler: ``I omega' = sum r x f``
with ``r_P = l_f a1``, ``r_Q = -l_r a1`` and ``r x f = r_x f_y - r_y f_x``. Written out this is
eqs. (4)-(6) with the sign and typo corrections of NOTES.md (see docs/PHYSICS.md).

The derivative is plain Python on floats: it runs four times per 0.1 ms substep.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from ssm_vehicle_sim.core.motor import DriveTrain
from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD, TyreCurve

State = tuple[float, float, float, float, float, float]
"""``(x [m], y [m], theta [rad], vx [m/s], vy [m/s], omega [rad/s])``."""


class Inputs(NamedTuple):
    """What the body feels during one RK4 step (held constant over it).

    Attributes:
        steer_cos: cos(delta_r) of the true rear steering angle.
        steer_sin: sin(delta_r).
        drive: drive command in [0, 1] (0: motor off, brake on).
        mu_s: front cornering compensation of the friction case.
        mu_f: rear cornering compensation of the friction case.
        kinetic_force: D_r = W_r mu_k of the friction case [N].
        front_cos: cos(delta_f) of the true front steering angle (1: not steered).
        front_sin: sin(delta_f) (0: not steered).
    """

    steer_cos: float
    steer_sin: float
    drive: float
    mu_s: float
    mu_f: float
    kinetic_force: float
    front_cos: float = 1.0
    front_sin: float = 0.0


class Evaluation(NamedTuple):
    """Accelerations and the forces behind them at one state."""

    ax: float               # CG acceleration x [m/s^2]
    ay: float               # CG acceleration y [m/s^2]
    alpha: float            # yaw acceleration [rad/s^2]
    front_slip: float       # beta_f [rad]
    rear_slip: float        # beta_r [rad]
    front_lateral: float    # U_f along n_lat_f of the front wheels [N]
    rear_lateral: float     # U_r along n_lat of the rear wheels [N]
    drive_force: float      # F along n_long of the rear wheels [N] (motor or brake)
    rear_friction: float    # magnitude of the rear kinetic friction [N]
    front_axle_speed: float  # |v_P| [m/s]
    rear_axle_speed: float   # |v_Q| [m/s]
    rear_drive_speed: float  # v_Q . n_long_r [m/s]


class VehicleDynamics:
    """Forces and accelerations of the vehicle body (see module docstring)."""

    def __init__(self, params: VehicleSimParams) -> None:
        v, t = params.vehicle, params.tyre
        self.mass = v.mass
        self.inertia = v.yaw_inertia
        self.l_f = v.l_f
        self.l_r = v.l_r
        self.front_tyre = TyreCurve(t.front_coefficients, t.beta_fit_max)
        self.rear_tyre = TyreCurve(t.rear_coefficients, t.beta_fit_max)
        self.tyres = t.tyres_per_axle
        self.slip_eps = t.slip_speed_epsilon
        self.friction_eps2 = params.friction.speed_epsilon ** 2
        self.drivetrain = DriveTrain(params.motor, v.tyre_radius, v.rear_load)
        self.front_rolling = v.rolling_resistance * v.front_load
        self.rear_rolling = v.rolling_resistance * v.rear_load

    # --- kinematics -------------------------------------------------------------------
    def rear_slip(self, state: State, steer_cos: float, steer_sin: float) -> float:
        """Rear slip angle beta_r [rad] at ``state`` with steering cos/sin of delta_r."""
        _, _, th, vx, vy, w = state
        c, s = math.cos(th), math.sin(th)
        cr, sr = c * steer_cos - s * steer_sin, s * steer_cos + c * steer_sin
        qx, qy = vx + w * self.l_r * s, vy - w * self.l_r * c
        along = qx * cr + qy * sr
        return math.atan2(-qx * sr + qy * cr, max(abs(along), self.slip_eps))

    def rear_grip_force(self, rear_slip: float, grip_mu_f: float) -> float:
        """Rear cornering force of the grip model at ``rear_slip`` [rad] [N]."""
        return self.rear_tyre.axle_force(rear_slip, grip_mu_f, self.tyres)

    # --- forces and accelerations -----------------------------------------------------
    def evaluate(self, state: State, inp: Inputs) -> Evaluation:
        """Accelerations and forces at ``state`` under ``inp``."""
        return Evaluation._make(self._evaluate(state, inp))

    def derivative(self, state: State, inp: Inputs) -> State:
        """d(state)/dt at ``state`` under ``inp``."""
        e = self._evaluate(state, inp)
        return (state[3], state[4], state[5], e[0], e[1], e[2])

    def _evaluate(self, state: State, inp: Inputs) -> tuple[float, ...]:
        """The fields of :class:`Evaluation` as a plain tuple (cheaper in the RK4 loop)."""
        _, _, th, vx, vy, w = state
        c, s = math.cos(th), math.sin(th)
        cd, sd = inp.steer_cos, inp.steer_sin
        cr, sr = c * cd - s * sd, s * cd + c * sd       # rear wheel heading n_long_r
        fd, gd = inp.front_cos, inp.front_sin
        cf, sf = c * fd - s * gd, s * fd + c * gd       # front wheel heading n_long_f
        lf, lr, eps = self.l_f, self.l_r, self.slip_eps
        tyres = self.tyres

        # front axle: velocity, slip, cornering force along n_lat_f
        px, py = vx - w * lf * s, vy + w * lf * c
        p_long, p_lat = px * cf + py * sf, -px * sf + py * cf
        beta_f = math.atan2(p_lat, max(abs(p_long), eps))
        u_f = -tyres * inp.mu_s * self.front_tyre.static_force(beta_f * DEG_PER_RAD)
        ffx, ffy = -u_f * sf, u_f * cf
        if self.front_rolling:
            roll = -self.front_rolling * p_long / math.sqrt(p_long * p_long + self.friction_eps2)
            ffx += roll * cf
            ffy += roll * sf

        # rear axle: velocity, slip, cornering force along n_lat_r, drive along n_long_r
        qx, qy = vx + w * lr * s, vy - w * lr * c
        q_long, q_lat = qx * cr + qy * sr, -qx * sr + qy * cr
        beta_r = math.atan2(q_lat, max(abs(q_long), eps))
        u_r = -tyres * inp.mu_f * self.rear_tyre.static_force(beta_r * DEG_PER_RAD)
        f_drive = self.drivetrain.force(q_long, inp.drive)
        f_long = f_drive
        if self.rear_rolling:
            f_long -= self.rear_rolling * q_long / math.sqrt(q_long * q_long + self.friction_eps2)
        frx = f_long * cr - u_r * sr
        fry = f_long * sr + u_r * cr
        q_speed2 = qx * qx + qy * qy
        friction = 0.0
        if inp.kinetic_force:
            k = inp.kinetic_force / math.sqrt(q_speed2 + self.friction_eps2)
            frx -= k * qx
            fry -= k * qy
            friction = k * math.sqrt(q_speed2)

        m = self.mass
        torque = lf * (c * ffy - s * ffx) - lr * (c * fry - s * frx)
        return ((ffx + frx) / m, (ffy + fry) / m, torque / self.inertia,
                beta_f, beta_r, u_f, u_r, f_drive, friction,
                math.sqrt(px * px + py * py), math.sqrt(q_speed2), q_long)
