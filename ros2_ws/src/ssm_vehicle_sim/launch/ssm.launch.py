"""ros2 launch ssm_vehicle_sim ssm.launch.py scenario:=high_speed record:=true

Starts the same graph as ./scripts/run, from the same description (config/graph.yaml via
ssm_vehicle_sim.graph): every node with its default parameter file, then the scenario file,
plus the plant wiring (nodes to wait for, progress topics to follow).

Arguments:
    scenario  name of a file in ssm_vehicle_sim/config/scenarios (without .yaml) or a path
    record    true: also start the recorder (bag in ``out``/bag)
    out       output folder for the recorder (default runs/launch)
"""
import os
import tempfile
from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from ssm_vehicle_sim import graph


def _scenario_path(value: str) -> str:
    if value.endswith('.yaml') or '/' in value:
        return str(Path(value).resolve())
    return str(graph.share_dir('ssm_vehicle_sim') / 'config' / 'scenarios' / f'{value}.yaml')


def _nodes(context):
    scenario = _scenario_path(LaunchConfiguration('scenario').perform(context))
    record = LaunchConfiguration('record').perform(context).lower() in ('1', 'true', 'yes')
    out = LaunchConfiguration('out').perform(context)
    nodes = graph.select(graph.load_graph(), ['record'] if record else [])
    wiring = graph.plant_wiring(nodes)
    # the wiring as a nested parameter file, given last so that it wins over the defaults and
    # the scenario (see graph.nested: a dotted key would lose to their nested values)
    fd, name = tempfile.mkstemp(prefix='ssm_launch_', suffix='.yaml')
    os.close(fd)
    wiring_file = graph.write_params_file(Path(name), {
        graph.PLANT: wiring, 'recorder': {'output_dir': str(Path(out) / 'bag')}})
    actions = []
    for spec in nodes:
        params = [str(p) for p in graph.param_files(spec)] + [scenario]
        if spec.name in (graph.PLANT, 'recorder'):
            params.append(str(wiring_file))
        actions.append(Node(package=spec.package, executable=spec.executable, name=spec.name,
                            parameters=params, output='screen'))
    return actions


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='high_speed'),
        DeclareLaunchArgument('record', default_value='false'),
        DeclareLaunchArgument('out', default_value='runs/launch'),
        OpaqueFunction(function=_nodes),
    ])
