"""Test 2: the integrator is fourth order on a real manoeuvre of the full model.

Smooth conditions: friction static (no case switches), ideal servos (the steering jumps
exactly at the 1 ms boundaries, which every tested step size resolves), slip angles that
never cross zero (the odd tyre curve has a jump in its second derivative there) and stay
inside the fitted range.
"""
from __future__ import annotations

import math

from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import IDEAL_SERVOS, on_circle, params

STEPS = 300   # 0.3 s


def final_state(physics_step: float, slips: list | None = None):
    start = on_circle(1.5)
    start['initial.lateral_speed'] -= 0.05     # off equilibrium: a real transient
    start['initial.yaw_rate'] += 0.3
    plant = Plant(params({**IDEAL_SERVOS, **start, 'friction.model': 'static',
                          'sim.physics_step': physics_step}))
    for k in range(STEPS):
        if slips is not None:
            out = plant.output()
            slips.append((out.front_slip, out.rear_slip))
        plant.step(Command(0.0, -0.42 + 0.1 * math.sin(k / 40.0), 1.0))
    return plant.state


def max_error(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


def test_halving_the_step_cuts_the_error_about_16_fold():
    slips: list = []
    reference = final_state(2e-5, slips)
    # premise of the test: smooth right-hand side along the whole manoeuvre
    assert all(f < 0.0 and r < 0.0 for f, r in slips[1:])
    assert max(abs(f) for f, _ in slips) < math.radians(30.0)
    e1 = max_error(final_state(2e-4), reference)
    e2 = max_error(final_state(1e-4), reference)
    e3 = max_error(final_state(5e-5), reference)
    assert e1 > 1e-10, 'the manoeuvre is too gentle to measure convergence'
    assert 12.0 < e1 / e2 < 20.0
    assert 12.0 < e2 / e3 < 20.0
