"""``tyre.rear_ackermann``: the physical model with each rear wheel on its own Ackermann angle.

The paper's body was modified for "perfect Ackermann geometry". The turn centre of a rolling
bicycle with wheel angles delta_f (front, P) and delta_r (rear, Q; the servos', i.e. the
bicycle's, angles) lies where the normals of the two wheels cross: in the body frame at Q,
``C = (-C_y tan delta_r, C_y)`` with ``C_y = L / (tan delta_f - tan delta_r)`` (front not
steered: on the front axle's line, ``C_y = -L / tan delta_r``). A rear wheel at ``y`` along a2
from Q (``+b/2`` left, ``-b/2`` right) rolls without slip about C when

    tan(delta_i) = tan(delta_r) / (1 - y / C_y)
                 = tan(delta_r) / (1 + y (tan(delta_r) - tan(delta_f)) / L),

so the inner wheel turns more than delta_r and the outer less (``delta_f = 0``: the paper's
``tan(delta_r) / (1 + y tan(delta_r) / L)``, bit for bit). The front axle stays one bicycle
wheel at delta_f (this model refines only the rear axle). Each rear wheel then has its
own velocity ``v_Q - omega y a1``, slip angle, normal load (the lateral transfer across the
axle, ``core.loads``: ``W_r/2 -+ F_y H / b``, the wheel on the side the lateral force points to
being the inner one), load-scaled steady force, relaxed lateral force (a state of its own),
half the drive force along its own heading and its own friction circle ``mu W_i``. This is
where lateral load transfer changes the axle force: ``W_in u(beta_in) + W_out u(beta_out)``
differs from ``W_r u(beta_r)`` when the two slip angles differ.

Reported per axle (``rear_lateral``, ``drive_force``): the two wheels' forces summed and
resolved along the bicycle's rear wheel axes ``n_lat_r``, ``n_long_r``; the rear limit is
``mu (W_in + W_out) = mu W_r``, which their resultant cannot exceed.
"""
from __future__ import annotations

import math

from ssm_vehicle_sim.core.dynamics import State
from ssm_vehicle_sim.core.params import VehicleSimParams
from ssm_vehicle_sim.core.physical import PhysicalBody, _circle
from ssm_vehicle_sim.core.tyre import DEG_PER_RAD


def wheel_steer(steer_cos: float, steer_sin: float, y: float, wheelbase: float,
                front_tan: float = 0.0) -> tuple[float, float]:
    """``(cos, sin)`` of the Ackermann angle of a rear wheel at ``y`` [m] (left positive)
    for the bicycle angle given by its cos/sin and the front angle's tangent ``front_tan``:
    ``tan d_i = tan d / (1 + y (tan d - tan d_f) / L)``."""
    t = steer_sin / steer_cos
    ti = t / (1.0 + y * (t - front_tan) / wheelbase)
    c = 1.0 / math.sqrt(1.0 + ti * ti)
    return c, ti * c


class AckermannBody(PhysicalBody):
    """:class:`PhysicalBody` with per-wheel rear steering angles (see module docstring).

    :attr:`lateral` is ``(F_f, F_rear_left, F_rear_right)`` [N].
    """

    def __init__(self, params: VehicleSimParams, state: State, steer_angle: float = 0.0) -> None:
        self.half_tread = 0.5 * params.vehicle.tread
        super().__init__(params, state, steer_angle)

    def zero_lateral(self) -> tuple[float, ...]:
        """Lateral force states, all zero: ``(F_f, F_rl, F_rr)`` [N]."""
        return (0.0, 0.0, 0.0)

    def _forces(self, state: State, cd: float, sd: float, drive: float,
                lat: tuple[float, ...], fd: float = 1.0, gd: float = 0.0) -> tuple:
        """As :meth:`PhysicalBody._forces`, the rear axle as two wheels."""
        f_lat, left_lat, right_lat = lat
        _, _, th, vx, vy, w = state
        c, s = math.cos(th), math.sin(th)
        cr, sr = c * cd - s * sd, s * cd + c * sd
        cf, sf = c * fd - s * gd, s * fd + c * gd
        front_tan = gd / fd
        lf, lr, eps, L = self.l_f, self.l_r, self.eps, self.wheelbase
        px, py = vx - w * lf * s, vy + w * lf * c
        p_long, p_lat = px * cf + py * sf, -px * sf + py * cf
        beta_f = math.atan2(p_lat, max(abs(p_long), eps))
        qx, qy = vx + w * lr * s, vy - w * lr * c
        q_long, q_lat = qx * cr + qy * sr, -qx * sr + qy * cr
        beta_r = math.atan2(q_lat, max(abs(q_long), eps))
        fx_f = 0.0
        if self.front_rolling:
            fx_f = -self.front_rolling * p_long / math.sqrt(p_long * p_long + self.feps2)
        fx_r = self.drivetrain.force(q_long, drive)
        if self.rear_rolling:
            fx_r -= self.rear_rolling * q_long / math.sqrt(q_long * q_long + self.feps2)
        # the wheels: Ackermann angle (body frame), heading (course frame), velocity, slip
        wheels = []
        for y, w_lat in ((self.half_tread, left_lat), (-self.half_tread, right_lat)):
            ci, si = wheel_steer(cd, sd, y, L, front_tan)
            hx, hy = c * ci - s * si, s * ci + c * si
            vwx, vwy = qx - w * y * c, qy - w * y * s
            along, across = vwx * hx + vwy * hy, -vwx * hy + vwy * hx
            beta = math.atan2(across, max(abs(along), eps))
            wheels.append((y, w_lat, ci, si, hx, hy, along, beta))
        # longitudinal transfer from the demand along a1 (half the drive on each wheel)
        f_body_long = fx_f * fd - f_lat * gd + sum(0.5 * fx_r * ci - wl * si for _, wl, ci, si, *_ in wheels)
        dw = f_body_long * self.cg_height / L
        w_f, w_r = self.static_front - dw, self.static_rear + dw
        w_f = w_f if w_f > 0.0 else 0.0
        w_r = w_r if w_r > 0.0 else 0.0
        # lateral transfer across the rear axle from its lateral force demand (body a2)
        f_rear_lat = sum(0.5 * fx_r * si + wl * ci for _, wl, ci, si, *_ in wheels)
        dw_lat = f_rear_lat * self.cg_height / self.tread
        dw_lat = max(-0.5 * w_r, min(0.5 * w_r, dw_lat))
        loads = (0.5 * w_r - dw_lat, 0.5 * w_r + dw_lat)    # left, right
        ss_f = -w_f * self.front_per_load * self.front_tyre.static_force(beta_f * DEG_PER_RAD)
        lim_f = self.front_mu * w_f
        uf, xf, slide_f = _circle(f_lat, fx_f, lim_f)
        beta_max = self.rear_tyre.beta_fit_max / DEG_PER_RAD
        ffx, ffy = xf * cf - uf * sf, xf * sf + uf * cf
        frx = fry = 0.0
        torque = lf * (c * ffy - s * ffx)
        targets, speeds = [ss_f], [p_long]
        slide_r = False
        for (y, w_lat, _, _, hx, hy, along, beta), load in zip(wheels, loads):
            targets.append(-load * self.rear_per_load
                           * self.rear_tyre.static_force(beta * DEG_PER_RAD))
            speeds.append(along)
            u, x, slide = _circle(w_lat, 0.5 * fx_r, self.rear_mu * load)
            slide_r = slide_r or slide or abs(beta) >= beta_max
            fx, fy = x * hx - u * hy, x * hy + u * hx
            frx += fx
            fry += fy
            rx, ry = -lr * c - y * s, -lr * s + y * c    # wheel position from the CG
            torque += rx * fy - ry * fx
        slide_f = slide_f or abs(beta_f) >= self.front_tyre.beta_fit_max / DEG_PER_RAD
        m = self.mass
        ur, xr = -frx * sr + fry * cr, frx * cr + fry * sr
        return ((ffx + frx) / m, (ffy + fry) / m, torque / self.inertia, tuple(targets),
                tuple(speeds), (beta_f, beta_r, uf, ur, xr, q_long, w_f, w_r, lim_f,
                                self.rear_mu * w_r, slide_f, slide_r, px, py, qx, qy))

    def wheel_slips(self, state: State, steer_cos: float, steer_sin: float,
                    front_tan: float = 0.0) -> tuple[float, float]:
        """Slip angles of the left and right rear wheels at ``state`` [rad] (``front_tan``:
        tan delta_f)."""
        _, _, th, vx, vy, w = state
        c, s = math.cos(th), math.sin(th)
        qx, qy = vx + w * self.l_r * s, vy - w * self.l_r * c
        out = []
        for y in (self.half_tread, -self.half_tread):
            ci, si = wheel_steer(steer_cos, steer_sin, y, self.wheelbase, front_tan)
            hx, hy = c * ci - s * si, s * ci + c * si
            vwx, vwy = qx - w * y * c, qy - w * y * s
            along, across = vwx * hx + vwy * hy, -vwx * hy + vwy * hx
            out.append(math.atan2(across, max(abs(along), self.eps)))
        return out[0], out[1]
