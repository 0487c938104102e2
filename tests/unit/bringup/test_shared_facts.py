"""Shared physical facts: set once for every node that needs them, never per node."""
from __future__ import annotations

from pathlib import Path

import pytest

from ssm_bringup import graph as graph_desc
from ssm_bringup import launcher
from ssm_bringup import scenario as scn

NODES = graph_desc.select(graph_desc.load_graph(), ['record'])


def _resolve(params, scenario='high_speed', defaults=None):
    sc = scn.load(scn.resolve(scenario))
    overrides = scn.run_overrides(NODES, params)
    return scn.check(sc, NODES, overrides, defaults if defaults is not None
                     else scn.node_defaults(NODES))


def test_the_shared_facts_and_who_declares_them():
    shared = scn.shared_facts(NODES)
    assert shared['course.radius'] == ['vehicle_sim', 'camera']
    assert shared['look_ahead'] == shared['focal_px'] == shared['camera_height'] == ['camera', 'controller']
    assert shared['vehicle.l_f'] == ['vehicle_sim', 'camera', 'mocap']
    assert shared['vehicle.l_r'] == ['vehicle_sim', 'mocap']
    assert 'seed' not in shared and 'noise_sigma' not in shared  # same name, different facts


@pytest.mark.parametrize('text', ['course.radius=0.6', '/**.course.radius=0.6'])
def test_one_override_without_a_node_reaches_every_node_that_declares_it(text):
    r = _resolve([text])
    assert r['vehicle_sim'].course.radius == r['camera'].course.radius == 0.6
    r = _resolve(['vehicle.l_f=0.08'])
    assert r['vehicle_sim'].vehicle.l_f == r['camera'].vehicle.l_f == r['mocap'].vehicle.l_f == 0.08


@pytest.mark.parametrize('text,names', [
    ('camera.look_ahead=0.3', 'look_ahead is a fact shared by camera, controller'),
    ('vehicle_sim.course.tape_gaps=[0.3, 0.6]', 'course.tape_gaps is a fact shared by vehicle_sim, camera'),
    ('mocap.vehicle.l_r=0.2', 'vehicle.l_r is a fact shared by vehicle_sim, mocap'),
])
def test_a_node_prefixed_override_of_a_shared_fact_is_refused_with_the_name_to_use(text, names):
    with pytest.raises(scn.ScenarioError, match=names):
        _resolve([text])


@pytest.mark.parametrize('text,message', [
    ('course.file=/no/such/course.yaml', r'^command line .*: course\.file: /no/such/course\.yaml does not exist'),
    ('look_ahead=-1', r'^command line .*: look_ahead: -1(\.0)? is out of range; allowed range is \[0\.05, 2\]'),
])
def test_a_bad_shared_value_is_named_as_the_user_set_it_not_as_one_nodes(text, message):
    with pytest.raises(scn.ScenarioError, match=message):
        _resolve([text])


def test_a_bad_node_value_keeps_its_node_prefix():
    with pytest.raises(scn.ScenarioError, match=r'^command line .*: controller\.kp: .* out of range'):
        _resolve(['controller.kp=-5'])


def test_overrides_that_are_neither_node_nor_shared_are_refused():
    with pytest.raises(scn.ScenarioError, match="'kp' is not a shared fact"):
        _resolve(['/**.kp=0.5'])
    with pytest.raises(scn.ScenarioError, match='SHARED_FACT=VALUE'):
        _resolve(['kp=0.5'])


def test_a_scenario_node_section_with_a_shared_fact_is_refused_with_file_and_line(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('# bad\ncamera:\n  ros__parameters:\n    course:\n      radius: 0.6\n')
    with pytest.raises(scn.ScenarioError, match=r'bad.yaml:5: camera.course.radius is a fact shared'):
        _resolve([], scenario=str(path))
    ok = tmp_path / 'ok.yaml'
    ok.write_text('# ok\n/**:\n  ros__parameters:\n    course:\n      radius: 0.6\n')
    r = _resolve([], scenario=str(ok))
    assert r['vehicle_sim'].course.radius == r['camera'].course.radius == 0.6


def test_default_files_that_disagree_on_a_fact_are_refused():
    defaults = scn.node_defaults(NODES)
    defaults['camera'] = {**defaults['camera'], 'look_ahead': 0.3}
    with pytest.raises(scn.ScenarioError, match=r'look_ahead is one fact but .*camera: 0\.3.*controller: 0\.225'):
        _resolve([], defaults=defaults)


def test_the_launcher_writes_a_shared_override_into_every_declaring_node_and_the_bag(tmp_path):
    args = launcher.parse_args(['--param', 'course.radius=0.6', '--param', 'look_ahead=0.3',
                                '--duration', '1'])
    plan = launcher.build_plan(args)
    path = launcher.write_overrides(tmp_path, plan)
    written = {node: flatten_yaml(path, node) for node in ('vehicle_sim', 'camera', 'controller', 'mocap')}
    assert written['vehicle_sim']['course.radius'] == written['camera']['course.radius'] == 0.6
    assert written['camera']['look_ahead'] == written['controller']['look_ahead'] == 0.3
    assert 'course.radius' not in written['controller'] and 'look_ahead' not in written['vehicle_sim']
    custom = flatten_yaml(path, 'recorder')['custom_data']
    assert 'course.radius=0.6' in custom and 'l_f=0.075' in custom


def flatten_yaml(path: Path, node: str) -> dict:
    import yaml
    from ssm_common.params import flat_params
    doc = yaml.safe_load(path.read_text())
    return flat_params(doc.get(node, {}).get('ros__parameters', {}))
