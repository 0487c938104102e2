"""Issue 7 "Bad parameters": refused at start-up (``-p`` on a node's command line, a
``--params-file``) with exit code 2 and one line naming the parameter and its bound, and at
run time (``set_parameters``) with the reason, the old value kept.

The node executables are run as installed (``ros2 run`` would run the same files).
"""
from __future__ import annotations

import math
import os
import subprocess
from dataclasses import dataclass

import pytest
import rclpy
from rclpy.parameter import Parameter

from ssm_common.params import param
from ssm_common.ros_params import declare_params, watch_params
from ssm_bringup.processes import executable_path
from ssm_bringup import graph as graph_desc

pytestmark = pytest.mark.node


def _run_node(name: str, *ros_args: str) -> subprocess.CompletedProcess:
    spec = next(s for s in graph_desc.load_graph() if s.name == name)
    return subprocess.run([executable_path(spec), '--ros-args', *ros_args], capture_output=True,
                          text=True, timeout=60, env=dict(os.environ), stdin=subprocess.DEVNULL)


@pytest.mark.parametrize('node,ros_args,needle', [
    ('controller', ('-p', 'kp:=7.5'), 'kp: 7.5 is out of range; allowed range is [0, 5]'),
    ('controller', ('-p', 'kp:=.nan'), 'kp: nan is not a finite number; allowed range is [0, 5]'),
    ('controller', ('-p', 'kp:=fast'), "kp: expected a number, got 'fast'"),
    ('controller', ('-p', 'steer_limit:=fast'), "steer_limit: expected a number [rad], got 'fast'"),
    ('vehicle_sim', ('-p', 'sim.physics_step:=.inf'), 'sim.physics_step: inf is not a finite number'),
    # only a lower bound: rclpy's range would let inf through
    ('vehicle_sim', ('-p', 'vehicle.mass:=.inf'), 'vehicle.mass: inf is not a finite number; allowed range is [0.01, inf] kg'),
    ('vehicle_sim', ('-p', 'tyre.front_coefficients:=[0.0, .nan, 0.0, 1.0, 0.0]'),
     'tyre.front_coefficients[1]: nan is not a finite number'),
    ('camera', ('-p', 'seed:=1.5'), 'seed: expected an integer, got 1.5'),
    ('mocap', ('-p', 'sample_rate:=true'), 'sample_rate: expected a number'),
    ('recorder', ('-p', 'max_chunk_age:=0.0'), 'max_chunk_age: 0.0 is out of range; allowed range is [0.01, 10] s'),
])
def test_bad_command_line_parameter_exits_2_with_one_line(node, ros_args, needle):
    res = _run_node(node, *ros_args)
    lines = [line for line in (res.stdout + res.stderr).splitlines() if line.strip()]
    assert res.returncode == 2, (res.returncode, lines)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f'[{node}] parameter error: ') and needle in lines[0], lines[0]
    assert not lines[0].endswith(' -'), lines[0]  # no unit printed for a dimensionless value


def test_bad_params_file_exits_2_naming_the_bound(tmp_path):
    f = tmp_path / 'bad.yaml'
    f.write_text('controller:\n  ros__parameters:\n    steer_limit: 2.5\n')
    res = _run_node('controller', '--params-file', str(f))
    lines = [line for line in (res.stdout + res.stderr).splitlines() if line.strip()]
    assert res.returncode == 2 and len(lines) == 1, lines
    assert 'steer_limit: 2.5 is out of range; allowed range is [0, 1.2] rad' in lines[0]


@dataclass(frozen=True)
class _Unbounded:
    gain: float = param(1.0, 'a dynamic float without a declared range', dynamic=True)
    fixed: float = param(2.0, 'a read-only float')


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf])
def test_run_time_nan_inf_refused_where_rclpy_has_no_range(ros_context, value):
    node = rclpy.create_node('unbounded', context=ros_context)
    try:
        state = {'p': declare_params(node, _Unbounded)}
        watch_params(node, lambda: state['p'], lambda new: state.update(p=new))
        res = node.set_parameters([Parameter('gain', Parameter.Type.DOUBLE, value)])[0]
        assert not res.successful and 'gain' in res.reason and 'not a finite number' in res.reason, \
            res.reason
        assert state['p'].gain == 1.0 and node.get_parameter('gain').value == 1.0
        assert node.set_parameters([Parameter('gain', Parameter.Type.DOUBLE, 3.0)])[0].successful
        assert state['p'].gain == 3.0
        res = node.set_parameters([Parameter('fixed', Parameter.Type.DOUBLE, 1.0)])[0]
        assert not res.successful and 'read-only' in res.reason.lower(), res.reason
        assert state['p'].fixed == 2.0
    finally:
        node.destroy_node()


@pytest.mark.parametrize('content,needle', [(None, 'Error opening YAML file'),
                                            ('camera:\n  ros__parameters:\n   seed: [1\n',
                                             'Error parsing')])
def test_an_unreadable_params_file_exits_2_naming_it_without_a_traceback(tmp_path, content, needle):
    path = tmp_path / 'params.yaml'
    if content is not None:
        path.write_text(content)
    res = _run_node('camera', '--params-file', str(path))
    assert res.returncode == 2, res.stderr
    assert f"[camera] bad command line: Couldn't parse params file: '--params-file {path}'" in res.stderr
    assert needle in res.stderr and 'Traceback' not in res.stderr
