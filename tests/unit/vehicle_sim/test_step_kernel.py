"""The compiled 1 ms plant step (core.step_kernel) equals the per-substep loop, bit for bit."""
from __future__ import annotations

import dataclasses
import random

import pytest

from ssm_common import jit
from ssm_vehicle_sim.core import step_kernel
from ssm_vehicle_sim.core.actuators import DeadTimeLine
from ssm_vehicle_sim.core.plant import Command, Plant

from .helpers import params

jit.activate(default=True)   # as the headless loop does (SSM_JIT=0: the kernel interpreted)

VARIANTS = {
    'defaults (2 m/s, drifts)': {},
    'static friction': {'friction.model': 'static'},
    'dead time off the substep grid': {'steer_servo.dead_time': 0.00453,
                                       'front_steer_servo.dead_time': 0.00017},
    'dead time on the substep grid': {'steer_servo.dead_time': 0.0042,
                                      'front_steer_servo.dead_time': 0.0067},
    'no dead time, no lag': {'steer_servo.dead_time': 0.0, 'steer_servo.time_constant': 0.0,
                             'arm_servo.time_constant': 0.0},
    'rate limited, quantised': {'steer_servo.rate_limit': 2.0, 'arm_servo.rate_limit': 3.0,
                                'steer_servo.sensor_resolution': 0.01,
                                'front_steer_servo.sensor_resolution': 0.02},
    'coarse physics step': {'sim.physics_step': 0.0005},
}


def _commands(seed: str, steps: int, front: bool) -> list[Command | None]:
    """Random targets that swing hard enough to drift, some steps without a command."""
    rnd = random.Random(seed)
    out: list[Command | None] = []
    steer = arm = ft = 0.0
    for k in range(steps):
        if rnd.random() < 0.1:
            out.append(None)
            continue
        steer = max(-0.7, min(0.7, steer + rnd.gauss(0.0, 0.05)))
        arm = max(-1.3, min(1.3, arm + rnd.gauss(0.0, 0.05)))
        if front and k > steps // 4:
            ft = max(-0.7, min(0.7, ft + rnd.gauss(0.0, 0.05)))
        out.append(Command(arm, steer, rnd.choice((1.0, 1.0, 1.0, 0.4, 0.0)), ft))
    return out


def _fields(plant: Plant) -> list[str]:
    return [repr(v) for v in dataclasses.astuple(plant.output())]


@pytest.mark.parametrize('front', [False, True], ids=['rear only', 'front steered'])
@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_fused_plant_step_equals_the_substep_loop(variant, front):
    p = params(VARIANTS[variant])
    fused, loop = Plant(p), Plant(p, fused=False)
    assert fused._fused and not loop._fused
    for k, cmd in enumerate(_commands(f'{variant}-{front}', 1500, front)):
        fused.step(cmd)
        loop.step(cmd)
        assert _fields(fused) == _fields(loop), k
    assert list(fused.friction.transitions) == list(loop.friction.transitions)
    assert fused.friction.entries == loop.friction.entries
    assert fused.front_active == loop.front_active == front
    if variant.startswith('defaults'):
        assert len(loop.friction.transitions) > 3      # the test went through the drift cases


def test_the_interpreted_kernel_gives_what_the_compiled_one_gives():
    p = params()
    compiled, interpreted = Plant(p), Plant(p)
    interpreted._kernel = step_kernel.plant_step
    for cmd in _commands('interpreted', 600, True):
        compiled.step(cmd)
        interpreted.step(cmd)
        assert _fields(compiled) == _fields(interpreted)


def test_two_targets_due_in_one_step_fall_back_to_the_substep_loop():
    """The plant pushes one target per step; were two due within a step, the kernel (one
    switch per step) would be wrong, so the plant steps that one substep by substep."""
    p = params({'steer_servo.dead_time': 0.0})
    fused, loop = Plant(p), Plant(p, fused=False)
    for plant in (fused, loop):
        plant.step(Command(0.0, 0.1, 1.0))
        t0 = plant.t_ns
        plant.steering.line.push(t0 + 200_000, 0.3)
        plant.steering.line.push(t0 + 600_000, -0.2)
        assert plant.steering.line.window(t0, t0 + 1_000_000, step_kernel.NO_DUE) is None
        plant.step(None)
    assert _fields(fused) == _fields(loop)
    assert fused.steering.servo.target == -0.2


def test_the_window_of_a_dead_time_line():
    line = DeadTimeLine(4_000_000, 0.5)
    assert line.window(0, 1_000_000, -1) == (0.5, -1, 0.5)
    line.push(0, 0.1)                    # due at 4 ms
    line.push(1_000_000, 0.2)            # due at 5 ms
    assert line.window(3_000_000, 4_000_000, -1) == (0.5, -1, 0.5)
    assert line.window(3_500_000, 4_500_000, -1) == (0.5, 4_000_000, 0.1)
    assert line.window(4_000_000, 5_000_000, -1) == (0.1, -1, 0.1)
