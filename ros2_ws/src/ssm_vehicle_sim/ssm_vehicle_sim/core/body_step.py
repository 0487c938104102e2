"""One RK4 step of the vehicle body with the derivative written into it (the plant's hot loop).

``BodyStepper.step(state, ...)`` returns exactly, bit for bit, what

    rk4_step(lambda y: dynamics.derivative(y, Inputs(...)), state, h)

returns (``integrator.rk4_step``, ``dynamics.VehicleDynamics.derivative``): the same
floating-point operations in the same order, only without the per-evaluation overhead
(no lambda, no ``Inputs`` tuple, no method calls for the tyre curve and the drive train,
constants read once per step as locals). tests/unit/vehicle_sim/test_body_step.py checks the
equality on random states and inputs.

What is left out changes no result: the derivative does not depend on the position, so the
stage positions ``x, y`` are never formed (only the stage heading is), and the forces that
only :meth:`~ssm_vehicle_sim.core.dynamics.VehicleDynamics.evaluate` reports (axle speeds,
friction magnitude) are not computed. Products and sums keep their order: where a factor is
computed once per step (e.g. ``-tyres * mu_s``) it is the very product the derivative forms
first, because Python evaluates ``-tyres * mu_s * U`` as ``(-tyres * mu_s) * U``; a product
used twice (``omega * l_f``) is formed once; ``-a * b + c`` is written ``c - a * b``, the
same IEEE operation (``x - y`` is defined as ``x + (-y)``, and ``(-a) * b == -(a * b)``).

``BodyStepper.substep`` is one physics substep of the plant: the friction case decided from
the start state (``FrictionModel.update`` with the grip model's rear force, as
``Plant.step`` did with ``dynamics.rear_slip`` and ``rear_grip_force``), then the RK4 step
under that case. The first RK4 stage evaluates the derivative at that same start state, so
the rear slip angle and tyre force the decision needs are the stage's own values.

Keep this module in step with ``dynamics.py``: a change to the equations there must be made
here too (the equality test fails otherwise).
"""
from __future__ import annotations

import math

from ssm_vehicle_sim.core.dynamics import State, VehicleDynamics
from ssm_common import jit
from ssm_vehicle_sim.core.friction import DRIFT, GRIP, SLIP, FrictionModel, next_case
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD, TyreCurve

Gains = tuple[float, float, float]
"""``(-tyres mu_s, -tyres mu_f, D_r [N])``: the factors of U_f, U_r and the kinetic friction."""


def _curve(tyre: TyreCurve) -> tuple[float, float, float, float, float, float]:
    """``(c4, c3, c2, c1, beta_fit_max [deg], saturation force [N])`` of a tyre curve."""
    return tyre.c4, tyre.c3, tyre.c2, tyre.c1, tyre.beta_fit_max, tyre.saturation_force


class BodyStepper:
    """Fused RK4 step of :class:`~ssm_vehicle_sim.core.dynamics.VehicleDynamics`.

    Args:
        dynamics: the body whose constants (mass, inertia, axle distances, tyre curves,
            drive train, rolling resistance, regularisation speeds) are copied once.
        friction: the plant's friction state machine, for :meth:`substep` (its case table
            is read once: the coefficients of each case become :data:`Gains`).
        rear_load: W_r [N], the factor of mu_k in the kinetic friction D_r = mu_k W_r.
        compiled: run the compiled kernel once :func:`ssm_common.jit.activate` has made it
            (the same results, bit for bit); False: its interpreted source.
    """

    def __init__(self, dynamics: VehicleDynamics, friction: FrictionModel | None = None,
                 rear_load: float = 0.0, compiled: bool = True) -> None:
        d, dt = dynamics, dynamics.drivetrain
        self.tyres = tyres = d.tyres
        self.friction = friction
        self._kernel = _compiled if compiled else jit.interpreted(_compiled)
        self._gains: tuple[float, ...] = (0.0,) * 9
        self._grip_gain = self._trigger_force = self._end_of_slip = 0.0
        if friction is not None:
            # the same products as Plant's Inputs(mu_k * rear_load) and -tyres * inp.mu_s,
            # cases 1, 2, 3 one after the other
            self._gains = tuple(float(g) for case in (GRIP, DRIFT, SLIP)
                                for g in (-tyres * friction.table[case].mu_s,
                                          -tyres * friction.table[case].mu_f,
                                          friction.table[case].mu_k * rear_load))
            self._grip_gain = float(-tyres * friction.table[GRIP].mu_f)  # rear_grip_force's
            self._trigger_force = float(friction.trigger_force)
            self._end_of_slip = float(friction.end_of_slip_angle)
        # body, front and rear tyre curves, motor: unpacked in one go at each step (floats
        # all, so that the compiled kernel has one signature: an int in a YAML changes no
        # product, int x float being the float of the int times the float)
        self._constants = tuple(float(c) for c in (
            (d.mass, d.inertia, d.l_f, d.l_r, d.slip_eps, d.friction_eps2, d.front_rolling,
             d.rear_rolling) + _curve(d.front_tyre) + _curve(d.rear_tyre)
            + (dt.duty, dt.stall_force, dt.rpm_per_speed, dt.no_load_speed, dt.brake_force,
               dt.brake_eps2)))

    def step(self, state: State, steer_cos: float, steer_sin: float, drive: float, mu_s: float,
             mu_f: float, kinetic_force: float, h: float, front_cos: float = 1.0,
             front_sin: float = 0.0) -> State:
        """State after one RK4 step of ``h`` [s] from ``state`` under constant inputs.

        Args:
            state: ``(x [m], y [m], theta [rad], vx [m/s], vy [m/s], omega [rad/s])``.
            steer_cos: cos(delta_r) of the true rear steering angle.
            steer_sin: sin(delta_r).
            drive: drive command in [0, 1] (0: motor off, brake on).
            mu_s: front cornering compensation of the friction case.
            mu_f: rear cornering compensation of the friction case.
            kinetic_force: D_r = W_r mu_k of the friction case [N].
            h: step length [s].
            front_cos: cos(delta_f) of the true front steering angle (1: not steered).
            front_sin: sin(delta_f).

        The arguments are the fields of ``dynamics.Inputs``; the result equals
        ``rk4_step(lambda y: dynamics.derivative(y, Inputs(...)), state, h)`` bit for bit.
        """
        tyres = self.tyres
        return self.substep(state, steer_cos, steer_sin, drive, 0, h,
                            (-tyres * mu_s, -tyres * mu_f, kinetic_force), front_cos, front_sin)

    def substep(self, state: State, steer_cos: float, steer_sin: float, drive: float,
                t_ns: int, h: float, gains: Gains | None = None, front_cos: float = 1.0,
                front_sin: float = 0.0) -> State:
        """One plant substep starting at ``t_ns`` [ns]: decide the friction case, then RK4.

        Equal to ``beta_r = dynamics.rear_slip(state, steer_cos, steer_sin)``,
        ``friction.update(t_ns, dynamics.rear_grip_force(beta_r, friction.grip_mu_f), beta_r)``
        and :meth:`step` with the coefficients of the case that holds then. With ``gains``
        given, the friction model is not asked and ``t_ns`` is not used (:meth:`step`).
        """
        if type(drive) is not float:
            drive = float(drive)
        f = self.friction
        if gains is None:
            new_state, case = self._kernel(
                state, steer_cos, steer_sin, front_cos, front_sin, drive, h, t_ns, True, f.case,
                f.case_start_ns, f.variable, self._trigger_force, f.drift_ns, self._end_of_slip,
                self._grip_gain, self._gains, self._constants)
            if case != f.case:
                f._enter(case, t_ns)
            return new_state
        g = (float(gains[0]), float(gains[1]), float(gains[2]))
        return self._kernel(state, steer_cos, steer_sin, front_cos, front_sin, drive, h, 0,
                            False, GRIP, 0, False, 0.0, 0, 0.0, 0.0, g + g + g,
                            self._constants)[0]


def rk4_substep(state: State, cd: float, sd: float, fd: float, gd: float, drive: float,
                h: float, t_ns: int, decide: bool, case: int, case_start_ns: int,
                variable: bool, trigger_force: float, drift_ns: int, end_of_slip: float,
                grip_gain: float, gains: tuple[float, ...],
                constants: tuple[float, ...]) -> tuple[State, int]:
    """``(state after one RK4 step of h [s], friction case of the step)``.

    ``cd, sd`` / ``fd, gd``: cos and sin of the rear / front steering angle. ``gains``: the
    :data:`Gains` of cases 1, 2, 3 one after the other (9 floats). With ``decide`` the case
    follows :func:`~ssm_vehicle_sim.core.friction.next_case` from ``case`` (begun at
    ``case_start_ns`` [ns]) on the rear slip and grip force of the first stage; else ``case``
    holds. ``constants``: :attr:`BodyStepper._constants`. Scalars only, compiled by
    :func:`ssm_common.jit.activate` (:data:`_compiled`).
    """
    (m, inertia, lf, lr, eps, feps2, front_rolling, rear_rolling,
     f4, f3, f2, f1, f_max, f_sat, r4, r3, r2, r1, r_max, r_sat,
     duty, stall, rpm_per_speed, no_load, brake, brake_eps2) = constants
    front_gain, rear_gain, kinetic_force = _case_gains(gains, case)
    motor_on = drive > 0.0
    duty_drive = duty * drive
    neg_brake = -brake
    neg_front_rolling = -front_rolling
    h2 = 0.5 * h

    x, y, th, vx, vy, w = state
    # stage k evaluates the derivative at heading sth and velocities (svx, svy, sw)
    sth, svx, svy, sw = th, vx, vy, w
    a3 = a4 = a5 = b0 = b1 = b2 = b3 = b4 = b5 = c0 = c1 = c2 = c3 = c4 = c5 = 0.0
    for stage in range(4):
        # --- derivative: VehicleDynamics._evaluate, accelerations only -------------
        # (the rear axle's slip comes first, for the friction decision; the values do not
        # depend on the order in which the independent axles are computed)
        c, s = math.cos(sth), math.sin(sth)
        cr, sr = c * cd - s * sd, s * cd + c * sd
        # rear axle: velocity, slip angle, tyre force U_static(beta_r)
        wl = sw * lr
        qx, qy = svx + wl * s, svy - wl * c
        q_long, q_lat = qx * cr + qy * sr, qy * cr - qx * sr    # = -qx * sr + qy * cr
        along = abs(q_long)
        if eps > along:                     # max(abs(q_long), eps)
            along = eps
        beta_r = math.atan2(q_lat, along)
        bd = beta_r * DEG_PER_RAD
        b = -bd if bd < 0.0 else bd         # TyreCurve.static_force, inlined
        if b >= r_max:
            u = r_sat
        else:
            u = (((r4 * b + r3) * b + r2) * b + r1) * b
        u_rear = -u if bd < 0.0 else u
        if decide and stage == 0:           # friction case of this substep
            case = _next_case(variable, case, case_start_ns, t_ns, grip_gain * u_rear,
                              beta_r, trigger_force, drift_ns, end_of_slip)
            front_gain, rear_gain, kinetic_force = _case_gains(gains, case)
        u_r = rear_gain * u_rear
        # front axle: velocity, slip angle, cornering force along n_lat_f
        cf, sf = c * fd - s * gd, s * fd + c * gd
        wl = sw * lf
        px, py = svx - wl * s, svy + wl * c
        p_long, p_lat = px * cf + py * sf, py * cf - px * sf    # = -px * sf + py * cf
        along = abs(p_long)
        if eps > along:
            along = eps
        bd = math.atan2(p_lat, along) * DEG_PER_RAD
        b = -bd if bd < 0.0 else bd
        if b >= f_max:
            u = f_sat
        else:
            u = (((f4 * b + f3) * b + f2) * b + f1) * b
        u_f = front_gain * (-u if bd < 0.0 else u)
        ffx, ffy = -u_f * sf, u_f * cf
        if front_rolling:
            roll = neg_front_rolling * p_long / math.sqrt(p_long * p_long + feps2)
            ffx += roll * cf
            ffy += roll * sf
        # rear axle forces: drive along n_long_r, cornering along n_lat_r, kinetic friction
        if motor_on:                        # DriveTrain.force, inlined
            f_long = stall * (duty_drive - q_long * rpm_per_speed / no_load)
        else:
            f_long = neg_brake * q_long / math.sqrt(q_long * q_long + brake_eps2)
        if rear_rolling:
            f_long -= rear_rolling * q_long / math.sqrt(q_long * q_long + feps2)
        frx = f_long * cr - u_r * sr
        fry = f_long * sr + u_r * cr
        if kinetic_force:
            k = kinetic_force / math.sqrt(qx * qx + qy * qy + feps2)
            frx -= k * qx
            fry -= k * qy
        torque = lf * (c * ffy - s * ffx) - lr * (c * fry - s * frx)
        ax, ay, alpha = (ffx + frx) / m, (ffy + fry) / m, torque / inertia
        # --- RK4 stages (integrator.rk4_step): derivative = (svx, svy, sw, ax, ay, alpha)
        if stage == 0:
            a3, a4, a5 = ax, ay, alpha
            sth, svx, svy, sw = th + h2 * w, vx + h2 * a3, vy + h2 * a4, w + h2 * a5
        elif stage == 1:
            b0, b1, b2, b3, b4, b5 = svx, svy, sw, ax, ay, alpha
            sth, svx, svy, sw = th + h2 * b2, vx + h2 * b3, vy + h2 * b4, w + h2 * b5
        elif stage == 2:
            c0, c1, c2, c3, c4, c5 = svx, svy, sw, ax, ay, alpha
            sth, svx, svy, sw = th + h * c2, vx + h * c3, vy + h * c4, w + h * c5
    # stage 3 (d): velocities svx, svy, sw and accelerations ax, ay, alpha
    h6 = h / 6.0
    return ((x + h6 * (vx + 2.0 * (b0 + c0) + svx),
             y + h6 * (vy + 2.0 * (b1 + c1) + svy),
             th + h6 * (w + 2.0 * (b2 + c2) + sw),
             vx + h6 * (a3 + 2.0 * (b3 + c3) + ax),
             vy + h6 * (a4 + 2.0 * (b4 + c4) + ay),
             w + h6 * (a5 + 2.0 * (b5 + c5) + alpha)), case)


def _case_gains(gains: tuple[float, ...], case: int) -> tuple[float, float, float]:
    """The :data:`Gains` of ``case`` (1, 2 or 3) out of the 9 of :func:`rk4_substep`."""
    if case == GRIP:
        return gains[0], gains[1], gains[2]
    if case == DRIFT:
        return gains[3], gains[4], gains[5]
    return gains[6], gains[7], gains[8]


_next_case = next_case
_compiled = rk4_substep
"""The kernel :class:`BodyStepper` calls: ``rk4_substep``, compiled once ``jit.activate`` ran."""
jit.register(__name__, _next_case=next_case, _case_gains=_case_gains, _compiled=rk4_substep)
