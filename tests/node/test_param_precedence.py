"""What the nodes see is what the launcher validated: its own parameter file, given last,
wins over the packages' defaults and the scenario for every key, also those the scenario
sets (``--laps`` on a scenario with ``sim.laps``, ``--param`` of a scenario key).

Each node's parameters are declared on a node in a private Context built from exactly the
command line the launcher gives that node's process, and compared with the launcher's plan.
"""
from __future__ import annotations

import pytest
import rclpy
from rclpy.node import Node

from ssm_common.params import flatten
from ssm_common.ros_params import declare_params
from ssm_bringup import launcher
from ssm_bringup import scenario as scn
from ssm_bringup import graph as graph_desc

pytestmark = pytest.mark.node


def _node_sees(spec, files) -> object:
    ctx = rclpy.Context()
    args = ['--ros-args', '-r', f'__node:={spec.name}']
    for f in files:
        args += ['--params-file', str(f)]
    rclpy.init(context=ctx, args=args)
    try:
        node = Node('probe', context=ctx, cli_args=None, automatically_declare_parameters_from_overrides=False)
        try:
            return declare_params(node, scn.params_class(spec))
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


@pytest.mark.parametrize('argv,expect', [
    (['--laps', '1'], {('vehicle_sim', 'sim.laps'): 1, ('vehicle_sim', 'sim.duration'): 0.0}),
    (['--scenario', 'low_speed', '--laps', '1'], {('vehicle_sim', 'sim.laps'): 1}),
    (['--duration', '2.5'], {('vehicle_sim', 'sim.duration'): 2.5, ('vehicle_sim', 'sim.laps'): 0}),
    (['--param', 'vehicle_sim.initial.speed=1.0', '--param', 'vehicle_sim.motor.drive_duty=0.45',
      '--param', 'controller.kp=0.9', '--seed', '5'],
     {('vehicle_sim', 'initial.speed'): 1.0, ('vehicle_sim', 'motor.drive_duty'): 0.45,
      ('controller', 'kp'): 0.9, ('camera', 'seed'): 5, ('mocap', 'seed'): 5}),
])
def test_every_node_sees_the_launchers_plan(tmp_path, argv, expect):
    _check_plan(tmp_path, argv, expect)


def _check_plan(tmp_path, argv, expect):
    tmp_path.mkdir(parents=True, exist_ok=True)
    plan = launcher.build_plan(launcher.parse_args(argv))
    extra = launcher.write_overrides(tmp_path, plan)
    scenario = launcher.write_scenario_params(tmp_path, plan)
    for spec in plan['nodes']:
        files = graph_desc.param_files(spec) + [scenario, extra]
        seen = flatten(_node_sees(spec, files))
        wanted = flatten(plan['resolved'][spec.name])
        if spec.name == 'recorder':
            wanted['output_dir'] = str(tmp_path / 'bag')
        assert seen == wanted, spec.name
        for (node, name), value in expect.items():
            if node == spec.name:
                assert seen[name] == value, (node, name)


def test_a_wildcard_section_loses_to_node_sections_and_to_the_command_line(tmp_path):
    # review: rcl applies a /** section after the node sections of earlier files, so passed
    # as it is, /** beat the scenario's own camera section and the launcher's overrides
    sc = tmp_path / 'wild.yaml'
    sc.write_text('/**:\n  ros__parameters:\n    seed: 3\n    noise_sigma: 0.0001\n'
                  '    course: {radius: 0.6}\n'
                  'camera:\n  ros__parameters:\n    noise_sigma: 2.0\n'
                  'vehicle_sim:\n  ros__parameters:\n    sim: {laps: 1}\n')
    _check_plan(tmp_path / 'a', ['--scenario', str(sc), '--seed', '5'],
                {('camera', 'seed'): 5, ('mocap', 'seed'): 5, ('camera', 'noise_sigma'): 2.0,
                 ('mocap', 'noise_sigma'): 0.0001, ('camera', 'course.radius'): 0.6,
                 ('vehicle_sim', 'course.radius'): 0.6})
    # a shared fact from the command line reaches every node over the scenario's /**
    _check_plan(tmp_path / 'c', ['--scenario', str(sc), '--param', 'course.radius=0.65'],
                {('camera', 'course.radius'): 0.65, ('vehicle_sim', 'course.radius'): 0.65})
    _check_plan(tmp_path / 'b', ['--scenario', str(sc), '--param', 'camera.seed=9'],
                {('camera', 'seed'): 9, ('mocap', 'seed'): 3})
