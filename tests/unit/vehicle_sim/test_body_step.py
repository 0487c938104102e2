"""The fused RK4 step (core.body_step) equals the generic rk4_step over the derivative, bit for bit."""
from __future__ import annotations

import math
import random

import pytest

from ssm_common import jit
from ssm_vehicle_sim.core.body_step import BodyStepper
from ssm_vehicle_sim.core.dynamics import Inputs, VehicleDynamics
from ssm_vehicle_sim.core.friction import FrictionModel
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
    delta_f = rnd.choice((0.0, 0.0, rnd.uniform(-0.6, 0.6)))   # front steering (issue 15)
    inp = Inputs(math.cos(delta), math.sin(delta), rnd.choice((0.0, 1.0, rnd.random())),
                 rnd.choice((0.9, 0.72)), rnd.choice((1.0, 0.54, 0.01)),
                 rnd.choice((0.0, 0.01 * 4.49, 0.81 * 4.49)), math.cos(delta_f), math.sin(delta_f))
    return state, inp, rnd.choice((1e-4, 1e-3, 2.5e-5))


jit.activate(default=True)   # as the headless loop does (SSM_JIT=0: both cases interpreted)
COMPILED = pytest.mark.parametrize('compiled', [True, False], ids=['compiled', 'interpreted'])
"""The kernel as machine code (ssm_common.jit, numba) and as the Python source it is made from."""


@COMPILED
@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_fused_step_is_rk4_of_the_derivative_bit_for_bit(variant, compiled):
    dyn = VehicleDynamics(params(VARIANTS[variant]))
    body = BodyStepper(dyn, compiled=compiled)
    rnd = random.Random(f'body-step-{variant}')
    for _ in range(3000):
        state, inp, h = _random_case(rnd)
        want = rk4_step(lambda y: dyn.derivative(y, inp), state, h)
        got = body.step(state, *inp[:6], h, *inp[6:])
        # repr compares the sign of zeros and NaN too
        assert list(map(repr, got)) == list(map(repr, want)), (state, inp, h)


@COMPILED
def test_fused_step_propagates_non_finite_states_like_the_generic_one(compiled):
    dyn = VehicleDynamics(params())
    body = BodyStepper(dyn, compiled=compiled)
    inp = Inputs(1.0, 0.0, 1.0, 0.9, 1.0, 0.0)
    for bad in (math.nan, math.inf, -math.inf):
        state = (0.0, 0.0, 0.3, bad, 0.5, 1.0)
        want = rk4_step(lambda y: dyn.derivative(y, inp), state, 1e-4)
        assert list(map(repr, body.step(state, *inp[:6], 1e-4))) == list(map(repr, want))


@COMPILED
@pytest.mark.parametrize('model', ['variable', 'static'])
def test_substep_decides_the_friction_case_like_the_plant_did(model, compiled):
    """substep = rear_slip + FrictionModel.update(grip force) + rk4_step under the case."""
    p = params({'friction.model': model})
    dyn = VehicleDynamics(p)
    w_r = p.vehicle.rear_load
    ref_friction, friction = FrictionModel(p.friction, w_r), FrictionModel(p.friction, w_r)
    body = BodyStepper(dyn, friction, w_r, compiled=compiled)
    rnd = random.Random(f'substep-{model}')
    for i in range(4000):
        state, inp, h = _random_case(rnd)
        t_ns = i * 100_000
        cd, sd, drive = inp.steer_cos, inp.steer_sin, inp.drive
        beta_r = dyn.rear_slip(state, cd, sd)
        ref_friction.update(t_ns, dyn.rear_grip_force(beta_r, ref_friction.grip_mu_f), beta_r)
        mu_s, mu_f, mu_k = ref_friction.coefficients
        ref_inp = Inputs(cd, sd, drive, mu_s, mu_f, mu_k * w_r, inp.front_cos, inp.front_sin)
        want = rk4_step(lambda y: dyn.derivative(y, ref_inp), state, h)
        got = body.substep(state, cd, sd, drive, t_ns, h, None, inp.front_cos, inp.front_sin)
        assert list(map(repr, got)) == list(map(repr, want)), (i, state, inp, h)
        assert (friction.case, friction.armed) == (ref_friction.case, ref_friction.armed)
    assert list(friction.transitions) == list(ref_friction.transitions)
    assert len(friction.transitions) > (10 if model == 'variable' else -1)


def test_the_kernel_is_compiled_once_compiling_is_on():
    """The speed of the headless loop depends on it (docs/BENCHMARK.md)."""
    from ssm_common import jit
    from ssm_vehicle_sim.core import body_step
    pytest.importorskip('numba')
    if not jit.activate(default=True):
        pytest.skip('SSM_JIT=0 in the environment')
    assert hasattr(body_step._compiled, 'py_func')
    assert jit.interpreted(body_step._compiled) is body_step.rk4_substep
    assert BodyStepper(VehicleDynamics(params()))._kernel is body_step._compiled


ACTIVE = """
import json, os, sys
from ssm_common import jit
from ssm_vehicle_sim.core import body_step
first = jit.activate(default=sys.argv[1] == 'on')
print(json.dumps([first, jit.active(), hasattr(body_step._compiled, 'py_func'),
                  'numba' in sys.modules]))
"""


@pytest.mark.parametrize('env,default,want', [
    (None, False, [False, False, False, False]),   # a ROS node: interpreted, numba not loaded
    (None, True, [True, True, True, True]),        # the headless loop: compiled
    ('1', False, [True, True, True, True]),        # SSM_JIT=1: compiled everywhere
    ('0', True, [False, False, False, False]),     # SSM_JIT=0: nowhere
])
def test_where_compiling_is_on(env, default, want):
    """``jit.activate``'s rule, each in a process of its own (it is once per process)."""
    import json
    import os
    import subprocess
    import sys
    pytest.importorskip('numba')
    environ = {k: v for k, v in os.environ.items() if k != 'SSM_JIT'}
    if env is not None:
        environ['SSM_JIT'] = env
    out = subprocess.run([sys.executable, '-c', ACTIVE, 'on' if default else 'off'], env=environ,
                         capture_output=True, text=True, check=True, timeout=120).stdout
    assert json.loads(out.strip().splitlines()[-1]) == want
