"""Parameters: scenarios valid, cross-field rules."""
from __future__ import annotations

import math

import pytest
import yaml

from ssm_common.params import ParameterError, iter_params, replace_flat

from ssm_vehicle_sim.core.params import VehicleSimParams, load_params

from .ideal_ssm import DEFAULTS_YAML, SCENARIOS as SCENARIO_DIR, scenario_params

SCENARIOS = ('high_speed', 'low_speed', 'static_friction', 'high_speed_physical')


def test_every_parameter_is_documented_with_a_unit_and_range_where_numeric():
    for p in iter_params(VehicleSimParams):
        assert p.spec.description, p.name
        if p.type is float and p.name.split('.')[0] not in ('initial', 'course'):
            assert p.spec.low is not None, p.name


@pytest.mark.parametrize('name', SCENARIOS)
def test_scenarios_are_valid_parameter_files(name):
    path = SCENARIO_DIR / f'{name}.yaml'
    text = path.read_text()
    assert text.startswith('# ')                       # one-line description for the launcher
    root = yaml.safe_load(text)
    assert 'vehicle_sim' in root
    load_params([path])                                # raises on any unknown or bad value


def test_scenario_contents():
    high, low, static, physical = (scenario_params(n) for n in SCENARIOS)
    assert high.initial.speed == 2.0 and high.motor.drive_duty == 1.0
    assert high.friction.model == 'variable'
    assert high.top_speed() == pytest.approx(2.2, abs=1e-3)
    assert low.top_speed() == pytest.approx(1.0, abs=0.02) and low.initial.speed == 1.0
    assert static.friction.model == 'static' and static.initial.speed == 2.0
    assert high.tyre.model == 'paper' and physical.tyre.model == 'physical'
    assert physical.initial == high.initial and physical.motor == high.motor
    assert (high.initial.x, high.initial.y, high.initial.theta) == (-0.5, -0.5, 0.0)


@pytest.mark.parametrize('step', [1e-4, 5e-5, 2.5e-5, 2e-4, 1e-3, 1e-6])
def test_physics_steps_that_divide_a_millisecond(step):
    p = replace_flat(VehicleSimParams(), {'sim.physics_step': step})
    assert p.sim.substeps * p.sim.physics_step_ns == 1_000_000


@pytest.mark.parametrize('step', [3e-4, 1.5e-4, 7e-6, 1.00000001e-4])
def test_physics_steps_that_do_not_divide_a_millisecond(step):
    with pytest.raises(ParameterError, match='sim.physics_step'):
        replace_flat(VehicleSimParams(), {'sim.physics_step': step})


def test_ranges_and_types_are_enforced():
    bad = [('sim.control_latency_steps', 0), ('sim.follower_window_steps', 1000),
           ('sim.clock_mode', 'fast'), ('friction.model', 'wet'), ('motor.drive_duty', 1.5),
           ('vehicle.mass', math.nan), ('tyre.beta_fit_max', math.inf), ('sim.lockstep_timeout', 0.0)]
    for name, value in bad:
        with pytest.raises(ParameterError, match=name.split('.')[-1]):
            replace_flat(VehicleSimParams(), {name: value})
    p = VehicleSimParams()
    assert p.sim.clock_mode == 'lockstep' and p.sim.control_latency_steps == 1
    assert p.sim.lockstep_timeout == 10.0 and p.sim.follower_window_steps == 25
    assert p.sim.duration == 0.0 and p.sim.substeps == 10


def test_tape_gaps_pairs_validated():
    p = replace_flat(VehicleSimParams(), {'course.tape_gaps': (0.1, 0.3, 1.0, 1.2)})
    assert p.course.gap_pairs() == ((0.1, 0.3), (1.0, 1.2))
    assert p.course.build().in_gap(0.2) and not p.course.build().in_gap(0.5)
    for gaps in [(0.1,), (0.3, 0.1), (0.1, 0.5, 0.4, 0.6), (4.0, 5.0)]:
        with pytest.raises(ParameterError, match='course'):
            replace_flat(VehicleSimParams(), {'course.tape_gaps': gaps})


def test_tyre_coefficients_need_five_values():
    with pytest.raises(ParameterError, match='front_coefficients'):
        replace_flat(VehicleSimParams(), {'tyre.front_coefficients': (1.0, 2.0)})


def test_load_params_overlays_in_order_and_accepts_integers(tmp_path):
    f = tmp_path / 'extra.yaml'
    f.write_text('/**:\n  ros__parameters:\n    initial: {speed: 1}\n'
                 'vehicle_sim:\n  ros__parameters:\n    motor.drive_duty: 0.5\n'
                 '    course: {tape_gaps: [1, 2]}\n')
    p = load_params([DEFAULTS_YAML, f], {'sim.duration': 3})
    assert p.initial.speed == 1.0 and isinstance(p.initial.speed, float)
    assert p.motor.drive_duty == 0.5 and p.sim.duration == 3.0
    assert p.course.tape_gaps == (1.0, 2.0)
    with pytest.raises(ParameterError, match='unknown parameter'):
        load_params([], {'vehicle.colour': 'red'})
