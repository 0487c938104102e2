"""``tyre.model = 'physical'``: the same body with tyre forces from first principles.

Per axle (front P, rear Q; both tyres of an axle share one slip angle, as in the bicycle
model), at every RK4 stage (docs/PHYSICS.md section 10):

1. **Load-scaled curves.** Each measured curve is normalised by the contact force it was
   measured at (eq. 8: ``tyre.front_measuring_load`` = 3.63 N per tyre, eq. 9:
   ``tyre.rear_measuring_load`` = 4.12 N) and scaled by the axle's actual normal load:
   ``F_ss = -W u(beta)``, ``u = U_static / W_meas`` (the paper: "the cornering force is
   proportionate to the contact force").
2. **Friction coefficient** from each curve's own peak: ``mu = U_static(beta_fit_max) / W_meas``
   (2.011 front, 2.014 rear), so the curve never asks more than ``mu W`` on its own.
3. **Quasi-static load transfer** (``core.loads``): static loads from m g, l_f, l_r; the net
   longitudinal ground force moves ``F_x H / L`` to the rear. Lateral transfer across an
   axle changes no axle force here (both tyres have one slip angle and a force proportional
   to their load, so the sum is ``W_axle u(beta)``); it only decides when an inner wheel lifts
   (:meth:`PhysicalBody.evaluate`).
4. **Relaxation.** The lateral force of each axle is a state: ``dF/dt = (V / sigma)(F_ss - F)``,
   ``V = max(|v_long|, tyre.slip_speed_epsilon)``, integrated by RK4 with the body.
5. **Friction circle.** Lateral ``F`` and longitudinal force (rear: drive or brake, both:
   rolling resistance) are scaled together onto the circle ``mu W`` when their resultant
   exceeds it: the axle slides, with the full limit as its force (the kinetic coefficients of
   Table 3 are relative to the paper's compensation factors and are not used).

The loads are computed from the force *demand* of the stage (before the circle), which keeps
the quasi-static transfer explicit (no algebraic loop); when an axle slides the transfer is
that of the demand. The front wheels point along ``theta + delta_f`` (front steering, issue 15;
``delta_f = 0`` for the paper's car leaves every product unchanged). Written as plain floats for speed; not fused like ``body_step`` because
this model is not the default (0.29 ms of CPU per plant step against the paper model's
0.16 ms, docs/PHYSICS.md section 10).
"""
from __future__ import annotations

import math
from typing import NamedTuple

from ssm_vehicle_sim.core.dynamics import State
from ssm_vehicle_sim.core.loads import static_axle_loads, wheel_loads
from ssm_vehicle_sim.core.motor import DriveTrain
from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD, TyreCurve

GRIP, SLIDE = 1, 3
"""Values of ``friction_case`` in this model: both axles inside their circle / one at it."""


class PhysicalEvaluation(NamedTuple):
    """Accelerations, forces and loads at one state (the fields of ``dynamics.Evaluation``
    first, in its order, then the physical model's own)."""

    ax: float
    ay: float
    alpha: float
    front_slip: float        # [rad]
    rear_slip: float         # [rad]
    front_lateral: float     # delivered lateral force of the front axle along n_lat [N]
    rear_lateral: float      # delivered lateral force of the rear axle along n_lat_r [N]
    drive_force: float       # delivered longitudinal force of the rear axle (drive/brake) [N]
    rear_friction: float     # 0: no separate kinetic friction in this model [N]
    front_axle_speed: float  # |v_P| [m/s]
    rear_axle_speed: float   # |v_Q| [m/s]
    rear_drive_speed: float  # v_Q . n_long_r [m/s]
    front_load: float        # W_f [N]
    rear_load: float         # W_r [N]
    front_limit: float       # mu_f W_f [N]
    rear_limit: float        # mu_r W_r [N]
    front_sliding: bool      # the front demand was outside its circle (or the curve saturated)
    rear_sliding: bool
    wheel_lifted: bool       # an inner wheel's quasi-static load reached zero


class PhysicalBody:
    """RK4 substep of the body with the physical tyre model (see module docstring).

    The plant's state stays ``(x, y, theta, vx, vy, omega)``; the relaxed lateral forces
    ``(F_f, F_r)`` [N] are kept here in :attr:`lateral` and advanced with every substep
    (``core.ackermann.AckermannBody``: one per rear wheel).

    Args:
        params: validated parameters (``vehicle``, ``tyre``, ``motor``, ``friction.speed_epsilon``).
        state: initial body state; the lateral forces start at their steady values there.
        steer_angle: initial true rear steering angle [rad].
    """

    def __init__(self, params: VehicleSimParams, state: State, steer_angle: float = 0.0) -> None:
        v, t = params.vehicle, params.tyre
        self.mass, self.inertia, self.l_f, self.l_r = v.mass, v.yaw_inertia, v.l_f, v.l_r
        self.wheelbase = v.l_f + v.l_r
        self.cg_height, self.tread = v.cg_height, v.tread
        self.eps = t.slip_speed_epsilon
        self.feps2 = params.friction.speed_epsilon ** 2
        self.sigma = t.relaxation_length
        self.front_tyre = TyreCurve(t.front_coefficients, t.beta_fit_max)
        self.rear_tyre = TyreCurve(t.rear_coefficients, t.beta_fit_max)
        self.front_per_load = 1.0 / t.front_measuring_load     # u = U_static / W_meas
        self.rear_per_load = 1.0 / t.rear_measuring_load
        self.front_mu = self.front_tyre.saturation_force / t.front_measuring_load
        self.rear_mu = self.rear_tyre.saturation_force / t.rear_measuring_load
        self.static_front, self.static_rear = static_axle_loads(v.mass, v.l_f, v.l_r)
        self.drivetrain = DriveTrain(params.motor, v.tyre_radius, self.static_rear)
        self.front_rolling = v.rolling_resistance * self.static_front
        self.rear_rolling = v.rolling_resistance * self.static_rear
        self.lateral: tuple[float, ...] = self.zero_lateral()
        e = self._forces(state, math.cos(steer_angle), math.sin(steer_angle), params.initial.drive,
                         self.lateral)
        self.lateral = e[3]   # steady values: no relaxation transient at t = 0

    def zero_lateral(self) -> tuple[float, ...]:
        """Lateral force states, all zero: ``(F_f, F_r)`` [N]."""
        return (0.0, 0.0)

    # --- forces at one stage ------------------------------------------------------------
    def _forces(self, state: State, cd: float, sd: float, drive: float,
                lat: tuple[float, ...], fd: float = 1.0, gd: float = 0.0) -> tuple:
        """``(ax, ay, alpha, steady lateral forces, wheel speeds for the relaxation, values
        for evaluate)`` at one stage, the tuples in the order of :attr:`lateral`; ``cd, sd``
        cos/sin of delta_r, ``fd, gd`` of delta_f (1, 0: front not steered)."""
        f_lat, r_lat = lat
        _, _, th, vx, vy, w = state
        c, s = math.cos(th), math.sin(th)
        cr, sr = c * cd - s * sd, s * cd + c * sd
        cf, sf = c * fd - s * gd, s * fd + c * gd
        lf, lr, eps = self.l_f, self.l_r, self.eps
        px, py = vx - w * lf * s, vy + w * lf * c
        p_long, p_lat = px * cf + py * sf, -px * sf + py * cf
        beta_f = math.atan2(p_lat, max(abs(p_long), eps))
        qx, qy = vx + w * lr * s, vy - w * lr * c
        q_long, q_lat = qx * cr + qy * sr, -qx * sr + qy * cr
        beta_r = math.atan2(q_lat, max(abs(q_long), eps))
        # longitudinal demand along each axle's wheels
        fx_f = 0.0
        if self.front_rolling:
            fx_f = -self.front_rolling * p_long / math.sqrt(p_long * p_long + self.feps2)
        fx_r = self.drivetrain.force(q_long, drive)
        if self.rear_rolling:
            fx_r -= self.rear_rolling * q_long / math.sqrt(q_long * q_long + self.feps2)
        # quasi-static longitudinal transfer from the demand along the body axis a1
        f_body_long = fx_f * fd - f_lat * gd + fx_r * cd - r_lat * sd
        dw = f_body_long * self.cg_height / self.wheelbase
        w_f, w_r = self.static_front - dw, self.static_rear + dw
        w_f = w_f if w_f > 0.0 else 0.0
        w_r = w_r if w_r > 0.0 else 0.0
        # steady lateral forces of the load-scaled curves, and the friction circles
        ss_f = -w_f * self.front_per_load * self.front_tyre.static_force(beta_f * DEG_PER_RAD)
        ss_r = -w_r * self.rear_per_load * self.rear_tyre.static_force(beta_r * DEG_PER_RAD)
        lim_f, lim_r = self.front_mu * w_f, self.rear_mu * w_r
        beta_max = self.front_tyre.beta_fit_max / DEG_PER_RAD
        uf, xf, slide_f = _circle(f_lat, fx_f, lim_f)
        ur, xr, slide_r = _circle(r_lat, fx_r, lim_r)
        slide_f = slide_f or abs(beta_f) >= beta_max
        slide_r = slide_r or abs(beta_r) >= self.rear_tyre.beta_fit_max / DEG_PER_RAD
        # force vectors in the course frame and the accelerations
        ffx, ffy = xf * cf - uf * sf, xf * sf + uf * cf
        frx, fry = xr * cr - ur * sr, xr * sr + ur * cr
        m = self.mass
        torque = lf * (c * ffy - s * ffx) - lr * (c * fry - s * frx)
        return ((ffx + frx) / m, (ffy + fry) / m, torque / self.inertia, (ss_f, ss_r),
                (p_long, q_long), (beta_f, beta_r, uf, ur, xr, q_long, w_f, w_r, lim_f, lim_r,
                                   slide_f, slide_r, px, py, qx, qy))

    def _derivative(self, state: State, lat: tuple[float, ...], cd: float, sd: float,
                    drive: float, fd: float = 1.0,
                    gd: float = 0.0) -> tuple[float, float, float, tuple[float, ...]]:
        """``(ax, ay, alpha, dF/dt of each lateral state)`` at a stage."""
        e = self._forces(state, cd, sd, drive, lat, fd, gd)
        eps, sigma = self.eps, self.sigma
        rates = tuple((abs(v) if abs(v) > eps else eps) / sigma * (target - f)
                      for v, target, f in zip(e[4], e[3], lat))
        return e[0], e[1], e[2], rates

    # --- the plant's interface -------------------------------------------------------------
    def substep(self, state: State, steer_cos: float, steer_sin: float, drive: float,
                t_ns: int, h: float, gains: None = None, front_cos: float = 1.0,
                front_sin: float = 0.0) -> State:
        """One RK4 step of ``h`` [s] of the body and the two lateral force states (``t_ns``
        and ``gains`` are not used: nothing here depends on time or friction cases; same
        signature as ``BodyStepper.substep``)."""
        x, y, th, vx, vy, w = state
        lat = self.lateral
        h2 = 0.5 * h
        d = self._derivative
        k1 = d(state, lat, steer_cos, steer_sin, drive, front_cos, front_sin)
        s2 = (x + h2 * vx, y + h2 * vy, th + h2 * w, vx + h2 * k1[0], vy + h2 * k1[1], w + h2 * k1[2])
        k2 = d(s2, tuple(f + h2 * r for f, r in zip(lat, k1[3])), steer_cos, steer_sin, drive,
               front_cos, front_sin)
        s3 = (x + h2 * s2[3], y + h2 * s2[4], th + h2 * s2[5],
              vx + h2 * k2[0], vy + h2 * k2[1], w + h2 * k2[2])
        k3 = d(s3, tuple(f + h2 * r for f, r in zip(lat, k2[3])), steer_cos, steer_sin, drive,
               front_cos, front_sin)
        s4 = (x + h * s3[3], y + h * s3[4], th + h * s3[5],
              vx + h * k3[0], vy + h * k3[1], w + h * k3[2])
        k4 = d(s4, tuple(f + h * r for f, r in zip(lat, k3[3])), steer_cos, steer_sin, drive,
               front_cos, front_sin)
        h6 = h / 6.0
        self.lateral = tuple(f + h6 * (a + 2.0 * (b + c) + e)
                             for f, a, b, c, e in zip(lat, k1[3], k2[3], k3[3], k4[3]))
        return (x + h6 * (vx + 2.0 * (s2[3] + s3[3]) + s4[3]),
                y + h6 * (vy + 2.0 * (s2[4] + s3[4]) + s4[4]),
                th + h6 * (w + 2.0 * (s2[5] + s3[5]) + s4[5]),
                vx + h6 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
                vy + h6 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
                w + h6 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2]))

    def evaluate(self, state: State, steer_cos: float, steer_sin: float,
                 drive: float, front_cos: float = 1.0,
                 front_sin: float = 0.0) -> PhysicalEvaluation:
        """Accelerations, delivered forces, loads and limits at ``state`` with the present
        lateral force states."""
        e = self._forces(state, steer_cos, steer_sin, drive, self.lateral, front_cos, front_sin)
        ax, ay, alpha = e[0], e[1], e[2]
        (beta_f, beta_r, uf, ur, xr, q_long, w_f, w_r, lim_f, lim_r,
         slide_f, slide_r, px, py, qx, qy) = e[5]
        lifted = (wheel_loads(w_f, uf, self.cg_height, self.tread).lifted
                  or wheel_loads(w_r, ur, self.cg_height, self.tread).lifted)
        return PhysicalEvaluation(ax, ay, alpha, beta_f, beta_r, uf, ur, xr, 0.0,
                                  math.sqrt(px * px + py * py), math.sqrt(qx * qx + qy * qy),
                                  q_long, w_f, w_r, lim_f, lim_r, slide_f, slide_r, lifted)

    def steady_lateral(self, state: State, steer_cos: float, steer_sin: float,
                       drive: float, front_cos: float = 1.0,
                       front_sin: float = 0.0) -> tuple[float, ...]:
        """The steady lateral forces [N] the relaxation drives :attr:`lateral` towards at
        ``state`` (the loads transferred by the present lateral forces)."""
        return self._forces(state, steer_cos, steer_sin, drive, self.lateral, front_cos,
                            front_sin)[3]

    def friction_case(self, evaluation: PhysicalEvaluation) -> int:
        """``friction_case`` to report: 3 (slide) when either axle is at its limit, else 1."""
        return SLIDE if (evaluation.front_sliding or evaluation.rear_sliding) else GRIP


def _circle(lateral: float, longitudinal: float, limit: float) -> tuple[float, float, bool]:
    """``(lateral, longitudinal, sliding)`` [N]: the demand scaled onto the circle of radius
    ``limit`` [N] when its resultant exceeds it, unchanged otherwise."""
    demand2 = lateral * lateral + longitudinal * longitudinal
    if demand2 <= limit * limit:
        return lateral, longitudinal, False
    k = limit / math.sqrt(demand2)
    return lateral * k, longitudinal * k, True
