"""Sweep specs: expansion into points, every refusal named, point ids (ssm_sweep.spec)."""
from __future__ import annotations

import math

import pytest

from ssm_sweep import keys
from ssm_sweep.errors import SpecError
from ssm_sweep.spec import parse

BASE = {'scenario': 'high_speed', 'duration': 1.0}


def spec(**kw):
    return parse({**BASE, **kw})


def test_grid_is_cartesian_in_key_order_with_seeds_innermost():
    s = spec(seeds=[1, 2], grid={'controller.rear_ratio': [-1.0, -2.0],
                                 'controller.kp': [0.5, 1.0, 1.5]})
    assert s.columns == ['controller.rear_ratio', 'controller.kp']
    got = [(p.values['controller.rear_ratio'], p.values['controller.kp'], p.seed) for p in s.points]
    assert got == [(r, k, seed) for r in (-1.0, -2.0) for k in (0.5, 1.0, 1.5) for seed in (1, 2)]
    assert [p.index for p in s.points] == list(range(12))
    p = s.points[3]   # ratio -1, kp 1.0, seed 2
    assert p.resolved['controller'].rear_ratio == -1.0 and p.resolved['controller'].kp == 1.0
    assert p.resolved['camera'].seed == 2 and p.resolved['mocap'].seed == 2
    assert p.resolved['vehicle_sim'].sim.duration == 1.0 and p.resolved['vehicle_sim'].sim.laps == 0


def test_together_zips_its_lists_into_one_axis():
    s = spec(grid={'controller.rear_ratio': [-1.0, -2.0]},
             together=[{'vehicle_sim.motor.drive_duty': [0.5, 1.0],
                        'vehicle_sim.initial.speed': [1.0, 2.0]}])
    pairs = [(p.values['vehicle_sim.motor.drive_duty'], p.values['vehicle_sim.initial.speed'])
             for p in s.points]
    assert pairs == [(0.5, 1.0), (1.0, 2.0)] * 2
    assert s.points[1].resolved['vehicle_sim'].motor.drive_duty == 1.0


def test_a_shared_fact_by_its_own_name_sets_every_node_that_holds_it():
    p = spec(grid={'look_ahead': [0.3]}).points[0]
    assert p.resolved['camera'].look_ahead == 0.3 and p.resolved['controller'].look_ahead == 0.3
    p = spec(grid={'vehicle.l_f': [0.08]}).points[0]
    assert p.resolved['vehicle_sim'].vehicle.l_f == 0.08 and p.resolved['mocap'].vehicle.l_f == 0.08


def test_top_speed_sets_no_load_speed_from_the_motor_formula():
    p = spec(grid={'top_speed': [2.2, 4.0]}).points
    vp = p[1].resolved['vehicle_sim']
    # V = N_f 2 pi r / (60 n_d) inverted with r = 0.0295 m, n_d = 4.57
    assert vp.motor.no_load_speed == pytest.approx(60 * 4.57 * 4.0 / (2 * math.pi * 0.0295))
    assert vp.top_speed() == pytest.approx(4.0) and vp.initial.speed == 4.0
    assert p[0].resolved['vehicle_sim'].motor.no_load_speed == pytest.approx(3255.0, abs=1.0)  # the stock motor


@pytest.mark.parametrize('raw, words', [
    ({'grid': {'controller.rear_ratoi': [-1.0]}}, ["unknown parameter 'controller.rear_ratoi'",
                                                    "did you mean 'controller.rear_ratio'"]),
    ({'grid': {'controller.rear_ratio': [-1.0, 0.5]}}, ['controller.rear_ratio: 0.5 is out of range',
                                                         'allowed [-4, 0]']),
    ({'grid': {'controller.rear_ratio': []}}, ['controller.rear_ratio: empty axis']),
    ({'grid': {'controller.kp': ['high']}}, ["'high' is not a number", 'needs numbers']),
    ({'grid': {'vehicle_sim.friction.model': ['static']}}, ["unknown parameter 'vehicle_sim.friction.model'"]),
    ({'grid': {'sim.control_latency_steps': [1]}}, ["unknown parameter 'sim.control_latency_steps'",
                                                     "did you mean 'vehicle_sim.sim.control_latency_steps'"]),
    ({'grid': {'vehicle_sim.sim.control_latency_steps': [1.5]}}, ['1.5 is not a whole number']),
    ({'grid': {'controller.kp': [1.0]}, 'together': [{'controller.kp': [1.0]}]},
     ['sets controller.kp, already set by controller.kp']),
    ({'grid': {'look_ahead': [0.3]}, 'set': {'look_ahead': 0.3}},
     ['sets /**.look_ahead, already set by look_ahead']),
    ({'grid': {'camera.look_ahead': [0.3]}}, ["unknown parameter 'camera.look_ahead'"]),
    ({'together': [{'controller.kp': [1.0, 2.0], 'controller.kd': [0.0]}]},
     ['the lists must have one length', 'controller.kp: 2, controller.kd: 1']),
    ({'grid': {'controller.kp': [1.0, 2.0]}, 'max_points': 1}, ['2 points exceed max_points = 1',
                                                                '--yes']),
    ({'grid': {'controller.kp': [1.0]}, 'laps': 2}, ['exactly one of duration']),
    ({'grid': {'controller.kp': [1.0]}, 'stability': {'max_front_eror': 0.1}},
     ["unknown threshold 'max_front_eror'", "did you mean 'max_front_error'"]),
    ({'grid': {'controller.kp': [1.0]}, 'stability': {'max_front_error': 5.0}},
     ['stability.max_front_error: 5.0 is out of range']),
    ({'grids': {'controller.kp': [1.0]}}, ["unknown key 'grids'", "did you mean 'grid'"]),
    ({}, ['no axis']),
    ({'grid': {'controller.kp': [1.0, 1.0]}}, ['resolve to the same parameters']),
    ({'grid': {'controller.kp': [1.0]}, 'scenario': 'nowhere'}, ["unknown scenario 'nowhere'"]),
])
def test_refusals_name_the_problem_and_the_allowed_values(raw, words):
    with pytest.raises(SpecError) as exc:
        spec(**raw)
    text = str(exc.value)
    assert '\n' not in text
    for w in words:
        assert w in text


def test_more_than_max_points_runs_with_allow_many():
    s = parse({**BASE, 'grid': {'controller.kp': [1.0, 2.0]}, 'max_points': 1}, allow_many=True)
    assert len(s.points) == 2


def test_laps_must_leave_a_lap_for_the_criterion():
    with pytest.raises(SpecError, match='leaves no lap after stability.skip_laps = 1'):
        parse({'scenario': 'high_speed', 'laps': 1, 'grid': {'controller.kp': [1.0]}})


def test_point_id_is_a_hash_of_the_resolved_parameters_and_seed():
    a = spec(grid={'top_speed': [3.0, 4.0]}, seeds=[1, 2]).points
    # the same physics written with the node parameters: the same ids
    b = spec(together=[{'vehicle_sim.motor.no_load_speed': [p.resolved['vehicle_sim'].motor.no_load_speed
                                                             for p in a[::2]],
                        'vehicle_sim.initial.speed': [3.0, 4.0]}], seeds=[1, 2]).points
    assert [p.id for p in a] == [p.id for p in b]
    assert len({p.id for p in a}) == 4 and all(len(p.id) == 12 for p in a)
    # any other resolved value (here the length of the run) changes it
    c = parse({'scenario': 'high_speed', 'duration': 2.0, 'grid': {'top_speed': [3.0, 4.0]},
               'seeds': [1, 2]}).points
    assert not {p.id for p in a} & {p.id for p in c}


def test_params_yaml_is_a_scenario_that_resolves_to_the_same_point(tmp_path):
    from ssm_sweep.spec import point_id, scenario_yaml
    p = spec(grid={'look_ahead': [0.3]}, set={'controller.rear_ratio': -2.5}, seeds=[4]).points[0]
    f = tmp_path / 'params.yaml'
    f.write_text(scenario_yaml(p.resolved))
    again = parse({'scenario': str(f), 'duration': 1.0, 'seeds': [4],
                   'grid': {'controller.kp': [1.0]}}).points[0]
    assert point_id(again.resolved, 4) == p.id


def test_key_lookup_knows_node_parameters_and_shared_facts():
    assert keys.lookup('controller.rear_ratio').range_text() == '[-4, 0]'
    assert keys.lookup('look_ahead').targets == (('/**', 'look_ahead'),)
    assert keys.lookup('look_ahead').range_text() == '[0.05, 2] m'
    assert keys.lookup('vehicle_sim.sim.control_latency_steps').integer
