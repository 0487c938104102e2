"""The ROS launch file and ./scripts/run start the same graph (issue 5).

ROS 2's launch and launch_ros are not installable here (not on PyPI; the PyPI package named
``launch`` is an unrelated one from 2017), so ``ros2 launch`` is checked this way only: the
launch file runs against stand-ins of the few classes it uses, and the nodes it would start
(package, executable, name, parameter files in order, plant wiring) are compared with the
launcher's plan.

The stand-ins are strict: each has the real Jazzy constructor signature (keyword-only where
the real one is) and refuses what the real class refuses for the calls the file makes,
checked in ``test_stand_ins_refuse_what_jazzy_refuses``. Sources (Jazzy API documentation,
https://docs.ros.org/en/jazzy/p/launch/ and https://docs.ros.org/en/jazzy/p/launch_ros/, and
the code they are generated from, github.com/ros2/launch and github.com/ros2/launch_ros):

* ``launch.LaunchDescription(initial_entities=None, *, deprecated_reason=None)``
  (launch/launch_description.py): an iterable of LaunchDescriptionEntity (the real one
  fails on anything else when it visits it; the stand-in refuses it at once).
* ``launch.actions.DeclareLaunchArgument(name, *, default_value=None, description=None,
  choices=None, **kwargs)`` (launch/actions/declare_launch_argument.py): the default goes
  through normalize_to_list_of_substitutions (text or substitutions only, TypeError
  otherwise); empty ``choices`` or a default not among them raise RuntimeError; other
  keywords go to ``Action.__init__(*, condition=None)``.
* ``launch.actions.OpaqueFunction(*, function, args=None, kwargs=None)``
  (launch/actions/opaque_function.py): TypeError if ``function`` is not callable; it is
  called as ``function(context, *args, **kwargs)`` and returns a list of entities or None.
* ``launch.substitutions.LaunchConfiguration(variable_name, *, default=None)``
  (launch/substitutions/launch_configuration.py): ``perform(context)`` reads
  ``context.launch_configurations`` and raises SubstitutionFailure for a name not set and
  no default.
* ``launch_ros.actions.Node(*, executable, package=None, name=None, namespace=None,
  exec_name=None, parameters=None, remappings=None, ros_arguments=None, arguments=None,
  **kwargs)`` (launch_ros/actions/node.py): ``parameters`` must be a list
  (ensure_argument_type, TypeError) of file paths (str / pathlib.Path) or dicts; the name is
  checked by validate_node_name; the other keywords go to ExecuteProcess, whose ``output``
  is one of 'screen', 'log', 'both', 'own_log' (launch/actions/execute_local.py) and which
  refuses unknown keywords (TypeError from ``Action.__init__``).
"""
from __future__ import annotations

import importlib.util
import pathlib
import re
import sys
import types
from pathlib import Path

import pytest
import yaml

from ssm_bringup import launcher
from ssm_bringup import graph


class SubstitutionFailure(Exception):
    """launch.substitutions.substitution_failure.SubstitutionFailure."""


class _Action:
    """launch.Action: ``__init__(self, *, condition=None)``; any other keyword is a TypeError."""

    def __init__(self, *, condition=None):
        self.condition = condition


def _text_or_substitutions(value, what):
    """launch.utilities.normalize_to_list_of_substitutions: str, a substitution or a list of them."""
    items = value if isinstance(value, (list, tuple)) else [value]
    for item in items:
        if not isinstance(item, (str, _Config)):
            raise TypeError(f'{what}: expected Text or Substitution, got {type(item).__name__}')


class _Config:
    """launch.substitutions.LaunchConfiguration(variable_name, *, default=None)."""

    def __init__(self, variable_name, *, default=None):
        _text_or_substitutions(variable_name, 'LaunchConfiguration variable_name')
        self.name, self.default = variable_name, default

    def perform(self, context):
        if self.name in context.launch_configurations:
            return context.launch_configurations[self.name]
        if self.default is None:
            raise SubstitutionFailure(f"launch configuration '{self.name}' does not exist")
        return self.default


_EXECUTE_PROCESS_KW = {'output', 'prefix', 'cwd', 'env', 'additional_env', 'shell', 'sigterm_timeout',
                       'sigkill_timeout', 'emulate_tty', 'output_format', 'cached_output', 'log_cmd',
                       'on_exit', 'respawn', 'respawn_delay', 'respawn_max_retries', 'condition'}
_NODE_NAME = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')   # rclpy validate_node_name


class _Node(_Action):
    """launch_ros.actions.Node (keyword-only, see the module docstring)."""

    def __init__(self, *, executable, package=None, name=None, namespace=None, exec_name=None,
                 parameters=None, remappings=None, ros_arguments=None, arguments=None, **kwargs):
        unknown = set(kwargs) - _EXECUTE_PROCESS_KW
        if unknown:
            raise TypeError(f'__init__() got an unexpected keyword argument {sorted(unknown)[0]!r}')
        super().__init__(condition=kwargs.get('condition'))
        if kwargs.get('output', 'log') not in ('screen', 'log', 'both', 'own_log'):
            raise ValueError(f"output must be 'screen', 'log', 'both' or 'own_log', got {kwargs['output']!r}")
        if parameters is not None:
            if not isinstance(parameters, list):
                raise TypeError(f"Node: 'parameters' must be a list, got {type(parameters).__name__}")
            for p in parameters:
                if not isinstance(p, (str, pathlib.Path, dict)):
                    raise TypeError(f'Node: a parameter entry must be a file path or a dict, got {p!r}')
        if name is not None and not _NODE_NAME.match(name):
            raise ValueError(f'Node: invalid node name {name!r}')
        self.kwargs = dict(executable=executable, package=package, name=name, namespace=namespace,
                           parameters=parameters, **kwargs)


class _Opaque(_Action):
    """launch.actions.OpaqueFunction(*, function, args=None, kwargs=None)."""

    def __init__(self, *, function, args=None, kwargs=None, **left_over):
        super().__init__(**left_over)
        if not callable(function):
            raise TypeError(f"OpaqueFunction expected a callable for 'function', got '{type(function)}'")
        self.function, self.args, self.kw = function, list(args or []), dict(kwargs or {})

    def execute(self, context):
        out = self.function(context, *self.args, **self.kw)
        if out is not None and not all(isinstance(e, _Action) for e in out):
            raise TypeError('OpaqueFunction returned something that is not a launch entity')
        return out


class _Declare(_Action):
    """launch.actions.DeclareLaunchArgument(name, *, default_value=None, description=None, choices=None)."""

    def __init__(self, name, *, default_value=None, description=None, choices=None, **kwargs):
        super().__init__(**kwargs)
        if default_value is not None:
            _text_or_substitutions(default_value, 'DeclareLaunchArgument default_value')
        if choices is not None:
            if len(choices) == 0:
                raise RuntimeError('Provided choices arg is empty. Use None to ignore the choice list.')
            if isinstance(default_value, str) and default_value not in choices:
                raise RuntimeError(f'Provided default_value "{default_value}" is not in provided '
                                   f'choices "{choices}".')
        self.name, self.default_value, self.choices = name, default_value, choices


class _Description:
    """launch.LaunchDescription(initial_entities=None, *, deprecated_reason=None)."""

    def __init__(self, initial_entities=None, *, deprecated_reason=None):
        self.entities = list(initial_entities) if initial_entities is not None else []
        for e in self.entities:
            if not isinstance(e, (_Action, _Description)):
                raise TypeError(f'LaunchDescription: {e!r} is not a launch entity')


def _fake_modules(monkeypatch):
    launch = types.ModuleType('launch')
    launch.LaunchDescription = _Description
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


def test_stand_ins_refuse_what_jazzy_refuses():
    ctx = types.SimpleNamespace(launch_configurations={'scenario': 'low_speed'})
    with pytest.raises(TypeError):
        _Node('ssm_camera', 'camera')                        # keyword-only
    with pytest.raises(TypeError):
        _Node(package='ssm_camera')                          # executable is required
    with pytest.raises(TypeError, match="'parameters' must be a list"):
        _Node(package='p', executable='e', parameters='params.yaml')
    with pytest.raises(TypeError, match='file path or a dict'):
        _Node(package='p', executable='e', parameters=[3])
    with pytest.raises(TypeError, match='unexpected keyword'):
        _Node(package='p', executable='e', param_files=['a.yaml'])
    with pytest.raises(ValueError, match='output'):
        _Node(package='p', executable='e', output='terminal')
    with pytest.raises(ValueError, match='invalid node name'):
        _Node(package='p', executable='e', name='vehicle-sim')
    with pytest.raises(TypeError):
        _Opaque(lambda context: [])                          # keyword-only
    with pytest.raises(TypeError, match='callable'):
        _Opaque(function='not callable')
    with pytest.raises(TypeError):
        _Declare('record', 'false')                          # default_value is keyword-only
    with pytest.raises(TypeError, match='default_value'):
        _Declare('record', default_value=False)              # text, not a bool
    with pytest.raises(RuntimeError, match='not in provided choices'):
        _Declare('record', default_value='maybe', choices=['true', 'false'])
    with pytest.raises(SubstitutionFailure, match="'out' does not exist"):
        _Config('out').perform(ctx)
    assert _Config('scenario').perform(ctx) == 'low_speed' and _Config('x', default='d').perform(ctx) == 'd'
    with pytest.raises(TypeError, match='not a launch entity'):
        _Description(['scenario'])
    with pytest.raises(TypeError, match='not a launch entity'):
        _Opaque(function=lambda context: ['node']).execute(ctx)


def _launch_nodes(monkeypatch, **args):
    _fake_modules(monkeypatch)
    path = graph.share_dir('ssm_bringup') / 'launch' / 'ssm.launch.py'
    spec = importlib.util.spec_from_file_location('ssm_launch_under_test', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    desc = module.generate_launch_description()
    assert isinstance(desc, _Description)
    defaults = {a.name: a.default_value for a in desc.entities if isinstance(a, _Declare)}
    ctx = types.SimpleNamespace(launch_configurations={**defaults, **args})
    opaque = next(a for a in desc.entities if isinstance(a, _Opaque))
    return [n.kwargs for n in opaque.execute(ctx)]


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
