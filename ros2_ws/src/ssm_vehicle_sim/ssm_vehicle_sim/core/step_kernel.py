"""One 1 ms plant step of the paper model as one compiled call: servos, friction, RK4.

``Plant.step`` of the paper model did, per substep, in Python: the rear (and front)
steering servo's dead-time line and lag, the arm servo's lag, then
:meth:`~ssm_vehicle_sim.core.body_step.BodyStepper.substep`. Ten substeps per sim ms made
that ten round trips between the interpreter and the compiled RK4 kernel, and the servos'
arithmetic interpreted. :func:`plant_step` runs the whole step in one call of compiled code
(:mod:`~ssm_common.jit`) with the same operations in the same order, so the
results are bit for bit those of the per-substep loop (tests/unit/vehicle_sim/test_step_kernel.py
compares the two, and :class:`~ssm_vehicle_sim.core.plant.Plant` keeps that loop for the
physical tyre model).

A dead-time line can release at most one new target inside one step: the plant pushes at
most one target per step, at its start, so due times are at least 1 ms apart. The caller
hands over the value that holds at the step's start and the next entry due before its end;
the kernel switches to it at the first substep at or after its due time, as
``DeadTimeLine.value_at`` does.

Friction transitions (at most one per substep) are written to a caller-owned int64 array
``(t_ns, from_case, to_case)`` per row, and their count returned, so that the
:class:`~ssm_vehicle_sim.core.friction.FrictionModel` keeps its history.
"""
from __future__ import annotations

import math

import numpy as np

from ssm_common import jit
from ssm_vehicle_sim.core import body_step
from ssm_vehicle_sim.core.actuators import clamp, lagged_step
from ssm_vehicle_sim.core.dynamics import State

NO_DUE = 2 ** 62
"""Due time [ns] that marks "no entry of a dead-time line is due within this step"."""

Servo = tuple[float, float, float, float, float, float]
"""``(angle [rad], target [rad], decay, max step [rad], max angle [rad], dt [s])`` of a
:class:`~ssm_vehicle_sim.core.actuators.LaggedServo` (decay = exp(-dt / tau))."""


_advance, _clamp = lagged_step, clamp   # the servos' own arithmetic (core.actuators)
_rk4_substep = body_step.rk4_substep


def plant_step(state: State, substeps: int, t0_ns: int, substep_ns: int, h: float,
               drive: float, rear: Servo, rear_now: float, rear_due: int, rear_next: float,
               front_active: bool, front: Servo, front_now: float, front_due: int,
               front_next: float, arm: Servo, case: int, case_start_ns: int, variable: bool,
               trigger_force: float, drift_ns: int, end_of_slip: float, grip_gain: float,
               gains: tuple[float, ...], constants: tuple[float, ...],
               transitions: np.ndarray) -> tuple[State, float, float, float, float, float,
                                                  float, float, float, int, int, int]:
    """Integrate one step of ``substeps`` substeps of ``substep_ns`` [ns] (``h`` [s]) from
    ``t0_ns`` [ns].

    Returns ``(state, rear angle, rear rate, rear target, front angle, front rate, front
    target, arm angle, arm rate, friction case, its start [ns], transitions written)``.
    ``rear_now`` is the rear line's value at ``t0_ns``; ``rear_next`` becomes due at
    ``rear_due`` [ns] (:data:`NO_DUE`: none in this step); the same for the front line, which
    is not stepped unless ``front_active``. Servo targets are clamped to the angle limit as
    ``LaggedServo.set_target`` does, and move as ``LaggedServo.advance`` (``lagged_step``);
    the arm's target is its own (no dead time).
    """
    r_angle, r_target, r_decay, r_step, r_max, r_dt = rear
    f_angle, f_target, f_decay, f_step, f_max, f_dt = front
    a_angle, a_target, a_decay, a_step, a_max, a_dt = arm
    r_rate = f_rate = a_rate = 0.0
    n_trans = 0
    fc, fs = 1.0, 0.0
    for i in range(substeps):
        t = t0_ns + i * substep_ns
        r_target = _clamp(rear_next if t >= rear_due else rear_now, r_max)
        r_angle, r_rate = _advance(r_angle, r_target, r_decay, r_step, r_max, r_dt)
        if front_active:
            f_target = _clamp(front_next if t >= front_due else front_now, f_max)
            f_angle, f_rate = _advance(f_angle, f_target, f_decay, f_step, f_max, f_dt)
        a_angle, a_rate = _advance(a_angle, a_target, a_decay, a_step, a_max, a_dt)
        if front_active:
            fc, fs = math.cos(f_angle), math.sin(f_angle)
        state, new_case = _rk4_substep(state, math.cos(r_angle), math.sin(r_angle), fc, fs,
                                       drive, h, t, True, case, case_start_ns, variable,
                                       trigger_force, drift_ns, end_of_slip, grip_gain, gains,
                                       constants)
        if new_case != case:
            transitions[n_trans, 0] = t
            transitions[n_trans, 1] = case
            transitions[n_trans, 2] = new_case
            n_trans += 1
            case, case_start_ns = new_case, t
    return (state, r_angle, r_rate, r_target, f_angle, f_rate, f_target, a_angle, a_rate,
            case, case_start_ns, n_trans)


def warm_up() -> None:
    """Load (or compile) :data:`compiled_plant_step` and the RK4 kernel now, with the
    argument types ``Plant`` and ``BodyStepper`` pass, so that start-up and not the first
    step pays for it (about 0.3 s once per process; a no-op without numba)."""
    servo = (0.0, 0.0, 0.0, 0.01, 0.6, 1e-4)
    compiled_plant_step((0.0,) * 6, 1, 0, 100_000, 1e-4, 0.0, servo, 0.0, NO_DUE, 0.0, False,
                        servo, 0.0, NO_DUE, 0.0, servo, 1, 0, True, 1.0, 1, 0.0, 0.0,
                        (0.0,) * 9, (1.0,) * 26, np.zeros((1, 3), dtype=np.int64))


compiled_plant_step = plant_step
""":func:`plant_step`, compiled once ``ssm_common.jit.activate`` ran."""
jit.register(__name__, _rk4_substep=body_step.rk4_substep, _advance=lagged_step, _clamp=clamp,
             compiled_plant_step=plant_step)
