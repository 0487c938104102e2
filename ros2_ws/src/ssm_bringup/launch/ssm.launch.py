"""ros2 launch ssm_bringup ssm.launch.py scenario:=high_speed record:=true

Starts the same graph as ./scripts/run, from the same description (config/graph.yaml via
ssm_bringup.graph): every node with its default parameter file, then the scenario (per
node, /** folded in: OUT/scenario_params.yaml), plus the plant wiring (nodes to wait for,
progress topics to follow: OUT/launch_wiring.yaml).

Arguments:
    scenario  name of a file in ssm_bringup/config/scenarios (without .yaml) or a path
    record    true: also start the recorder (bag in ``out``/bag)
    out       output folder for those two files and the recorder's bag (default runs/launch)
"""
from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from ssm_bringup import graph


def _scenario_path(value: str) -> str:
    if value.endswith('.yaml') or '/' in value:
        return str(Path(value).resolve())
    return str(graph.share_dir('ssm_bringup') / 'config' / 'scenarios' / f'{value}.yaml')


def _nodes(context):
    scenario = _scenario_path(LaunchConfiguration('scenario').perform(context))
    record = LaunchConfiguration('record').perform(context).lower() in ('1', 'true', 'yes')
    out = LaunchConfiguration('out').perform(context)
    nodes = graph.select(graph.load_graph(), ['record'] if record else [])
    wiring = graph.plant_wiring(nodes)
    # the scenario per node (/** folded in) and then the wiring, as nested parameter files in
    # OUT, so that each file wins over the ones before it (see graph.scenario_per_node and
    # graph.nested for the rcl rules that make this necessary)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    scenario_file = graph.write_params_file(
        folder / 'scenario_params.yaml', graph.scenario_per_node(Path(scenario), [n.name for n in nodes]))
    wiring_file = graph.write_params_file(folder / 'launch_wiring.yaml', {
        graph.PLANT: wiring, 'recorder': {'output_dir': str(folder / 'bag')}})
    actions = []
    for spec in nodes:
        params = [str(p) for p in graph.param_files(spec)] + [str(scenario_file)]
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
