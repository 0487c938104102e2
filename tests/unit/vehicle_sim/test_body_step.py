"""The fused RK4 step (core.body_step) equals the generic rk4_step over the derivative, bit for bit."""
from __future__ import annotations

import math
import random

import pytest

from ssm_vehicle_sim.core.body_step import BodyStepper
from ssm_vehicle_sim.core.dynamics import Inputs, VehicleDynamics
from ssm_vehicle_sim.core.integrator import rk4_step

from .helpers import params

VARIANTS = {
    'defaults': {},
    'rolling resistance': {'vehicle.rolling_resistance': 0.03},
    'small epsilons': {'tyre.slip_speed_epsilon': 1e-4, 'friction.speed_epsilon': 1e-5,
                       'motor.brake_speed_epsilon': 1e-4},
    'low saturation': {'tyre.beta_fit_max': 2.0, 'motor.drive_duty': 0.45},
}


def _random_case(rnd: random.Random) -> tuple[tuple[float, ...], Inputs, float]:
    """A state (slow to fast, slipping both ways, some exact zeros) and inputs."""
    def speed(scale: float) -> float:
        return rnd.choice((0.0, -0.0, rnd.gauss(0.0, scale), rnd.gauss(0.0, 1e-3)))

    state = (rnd.uniform(-2.0, 2.0), rnd.uniform(-2.0, 2.0), rnd.uniform(-10.0, 10.0),
             speed(2.0), speed(2.0), speed(8.0))
    delta = rnd.choice((0.0, rnd.uniform(-0.6, 0.6)))
    inp = Inputs(math.cos(delta), math.sin(delta), rnd.choice((0.0, 1.0, rnd.random())),
                 rnd.choice((0.9, 0.72)), rnd.choice((1.0, 0.54, 0.01)),
                 rnd.choice((0.0, 0.01 * 4.49, 0.81 * 4.49)))
    return state, inp, rnd.choice((1e-4, 1e-3, 2.5e-5))


@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_fused_step_is_rk4_of_the_derivative_bit_for_bit(variant):
    dyn = VehicleDynamics(params(VARIANTS[variant]))
    body = BodyStepper(dyn)
    rnd = random.Random(f'body-step-{variant}')
    for _ in range(3000):
        state, inp, h = _random_case(rnd)
        want = rk4_step(lambda y: dyn.derivative(y, inp), state, h)
        got = body.step(state, *inp, h)
        # repr compares the sign of zeros and NaN too
        assert list(map(repr, got)) == list(map(repr, want)), (state, inp, h)


def test_fused_step_propagates_non_finite_states_like_the_generic_one():
    dyn = VehicleDynamics(params())
    body = BodyStepper(dyn)
    inp = Inputs(1.0, 0.0, 1.0, 0.9, 1.0, 0.0)
    for bad in (math.nan, math.inf, -math.inf):
        state = (0.0, 0.0, 0.3, bad, 0.5, 1.0)
        want = rk4_step(lambda y: dyn.derivative(y, inp), state, 1e-4)
        assert list(map(repr, body.step(state, *inp, 1e-4))) == list(map(repr, want))
