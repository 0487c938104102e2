"""The ROS launch file and ./scripts/run start the same graph (issue 5).

launch and launch_ros are not installable here, so this test gives the launch file minimal
stand-ins for the few classes it uses, runs it, and compares the nodes it would start
(package, executable, name, parameter files in order, plant wiring) with the launcher's plan.
"""
from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest
import yaml

from ssm_bringup import launcher
from ssm_bringup import graph


class _Config:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context.values[self.name]


class _Node:
    def __init__(self, **kwargs):
        self.kwargs = kwargs


class _Opaque:
    def __init__(self, function):
        self.function = function


class _Declare:
    def __init__(self, name, default_value=''):
        self.name, self.default_value = name, default_value


def _fake_modules(monkeypatch):
    launch = types.ModuleType('launch')
    launch.LaunchDescription = list
    actions = types.ModuleType('launch.actions')
    actions.DeclareLaunchArgument, actions.OpaqueFunction = _Declare, _Opaque
    subs = types.ModuleType('launch.substitutions')
    subs.LaunchConfiguration = _Config
    launch_ros = types.ModuleType('launch_ros')
    ros_actions = types.ModuleType('launch_ros.actions')
    ros_actions.Node = _Node
    for name, mod in {'launch': launch, 'launch.actions': actions, 'launch.substitutions': subs,
                      'launch_ros': launch_ros, 'launch_ros.actions': ros_actions}.items():
        monkeypatch.setitem(sys.modules, name, mod)


def _launch_nodes(monkeypatch, **args):
    _fake_modules(monkeypatch)
    path = graph.share_dir('ssm_bringup') / 'launch' / 'ssm.launch.py'
    spec = importlib.util.spec_from_file_location('ssm_launch_under_test', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    desc = module.generate_launch_description()
    defaults = {a.name: a.default_value for a in desc if isinstance(a, _Declare)}
    ctx = types.SimpleNamespace(values={**defaults, **args})
    opaque = next(a for a in desc if isinstance(a, _Opaque))
    return [n.kwargs for n in opaque.function(ctx)]


@pytest.mark.parametrize('record', [True, False])
def test_launch_file_starts_the_launchers_graph(monkeypatch, record, tmp_path):
    nodes = _launch_nodes(monkeypatch, scenario='high_speed', record=str(record).lower(),
                          out=str(tmp_path))
    args = launcher.parse_args(['--scenario', 'high_speed'] + ([] if record else ['--no-record']))
    plan = launcher.build_plan(args)
    assert [(n['package'], n['executable'], n['name']) for n in nodes] == \
        [(s.package, s.executable, s.name) for s in plan['nodes']]
    wiring_files = set()
    for kw, spec in zip(nodes, plan['nodes']):
        files = kw['parameters']
        assert files[:-1 if spec.name in (graph.PLANT, 'recorder') else None] == \
            [str(p) for p in graph.param_files(spec)] + [str(tmp_path / 'scenario_params.yaml')]
        if spec.name in (graph.PLANT, 'recorder'):
            wiring_files.add(files[-1])  # the wiring comes last, so that it wins
    doc = yaml.safe_load(Path(wiring_files.pop()).read_text())
    assert not wiring_files  # one file for both
    wiring = doc[graph.PLANT]['ros__parameters']['ros']  # nested, like the files before it
    assert {f'ros.{k}': v for k, v in wiring.items()} == graph.plant_wiring(plan['nodes'])
    expected_followers = ['/ssm/mocap/progress'] + (['/ssm/recorder/progress'] if record else [])
    assert wiring['followers'] == expected_followers
    assert doc['recorder']['ros__parameters']['output_dir'] == str(tmp_path / 'bag')


def test_graph_file_names_every_package_of_the_workspace():
    src = Path(__file__).resolve().parents[3] / 'ros2_ws' / 'src'
    node_packages = {s.package for s in graph.load_graph()}
    assert node_packages == {'ssm_vehicle_sim', 'ssm_camera', 'ssm_controller', 'ssm_mocap', 'ssm_recorder'}
    assert all((src / p / 'package.xml').is_file() for p in node_packages)
