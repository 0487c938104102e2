"""scripts/param (ssm_tools.param_tool) against a node of this test process that declares its
parameters the way every ssm-sim node does (ssm_common.ros_params), so the refusals are the
nodes' own. The tool runs as a subprocess in this process's DDS domain (tests/conftest.py).
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.executors import SingleThreadedExecutor

from ssm_common.params import param
from ssm_common.ros_params import declare_params, watch_params

pytestmark = pytest.mark.node

ROOT = Path(__file__).resolve().parents[2]
NODE = 'param_tool_test_node'


@dataclass(frozen=True)
class _Gains:
    kp: float = param(0.5, 'proportional gain', low=0.0, high=5.0, dynamic=True)
    limit: float = param(0.6, 'steering limit', unit='rad', low=0.0, high=1.2)
    mode: str = param('fast', 'a choice', choices=('fast', 'slow'), dynamic=True)


ARRAYS = 'param_tool_arrays'  # in namespace /ns: plain rclpy parameters of every array type


@pytest.fixture(scope='module')
def remote():
    """The node, spun in a thread; yields its live parameter dataclass holder."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(NODE, context=context)
    state = {'p': declare_params(node, _Gains)}
    watch_params(node, lambda: state['p'], lambda new: state.update(p=new))
    arrays = rclpy.create_node(ARRAYS, namespace='/ns', context=context)
    for name, value in (('d', [1.0, 2.0]), ('s', ['a', 'b']), ('i', [1, 2]), ('text', 'x'),
                        ('a', 2), ('a.b', 1)):
        arrays.declare_parameter(name, value)
    state['arrays'] = arrays
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(arrays)
    thread = threading.Thread(target=ex.spin, daemon=True)
    thread.start()
    try:
        yield state
    finally:
        ex.shutdown(timeout_sec=2.0)
        arrays.destroy_node()
        node.destroy_node()
        rclpy.shutdown(context=context)
        thread.join(timeout=5.0)


def tool(*args: str, wrapper: bool = False) -> subprocess.CompletedProcess:
    cmd = [str(ROOT / 'scripts' / 'param')] if wrapper else [sys.executable, '-m', 'ssm_tools.param_tool']
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=60,
                          env=dict(os.environ))


@pytest.mark.slow  # 10-25 s each at load 19: a node in a subprocess and several tool runs
def test_list_get_describe_and_dump(remote):
    res = tool('list', f'/{NODE}', wrapper=True)
    assert res.returncode == 0, res.stderr
    names = res.stdout.split()
    assert {'kp', 'limit', 'mode'} <= set(names)
    assert tool('get', NODE, 'kp').stdout.strip() == 'kp: 0.5'
    text = tool('describe', NODE, 'limit').stdout
    assert 'Type: double' in text and 'steering limit' in text and 'Read only: true' in text
    assert 'Allowed range: [0, 1.2]' in text
    dump = yaml.safe_load(tool('dump', NODE).stdout)
    assert dump[NODE]['ros__parameters']['kp'] == 0.5 and dump[NODE]['ros__parameters']['mode'] == 'fast'


@pytest.mark.slow
def test_set_changes_the_node_and_refusals_say_why(remote):
    res = tool('set', NODE, 'kp', '1')  # YAML 1 for a double parameter means 1.0
    assert res.returncode == 0 and 'Set parameter successful: kp: 1.0' in res.stdout, res.stderr
    assert remote['p'].kp == 1.0
    res = tool('set', NODE, 'kp', '7.5')
    assert res.returncode == 1 and 'refused kp = 7.5' in res.stderr and 'out of range' in res.stderr
    res = tool('set', NODE, 'mode', 'medium')
    assert res.returncode == 1 and 'is not one of fast, slow' in res.stderr, res.stderr
    res = tool('set', NODE, 'limit', '0.3')
    assert res.returncode == 1 and 'read-only' in res.stderr.lower(), res.stderr
    assert remote['p'].kp == 1.0 and remote['p'].mode == 'fast' and remote['p'].limit == 0.6
    res = tool('get', NODE, 'kpp')
    assert res.returncode == 1 and 'has no parameter kpp' in res.stderr


def test_a_missing_node_is_named_with_the_nodes_seen(remote):
    res = tool('get', '/no_such_node', 'kp', '--wait', '2')
    assert res.returncode == 1 and 'node /no_such_node not found within 2 s' in res.stderr
    assert f'/{NODE}' in res.stderr  # the nodes it did see
    assert tool('get', NODE, 'kp', '--wait', '-1').returncode == 2


@pytest.mark.slow
def test_arrays_empty_values_and_namespaced_dump(remote, tmp_path, ros_context):
    # review: [] was sent as a byte array, '' as "undeclare", a dict raised a traceback, a
    # dump of a namespaced node did not apply back to it, and 'a' beside 'a.b' crashed dump
    arrays = remote['arrays']
    target = f'/ns/{ARRAYS}'
    for name, text, want in (('d', '[]', []), ('s', '[]', []), ('i', '[3, 4]', [3, 4]),
                             ('d', '[1, 2.5]', [1.0, 2.5]), ('text', "''", ''),
                             ('text', '~', '~')):
        res = tool('set', target, name, text)
        assert res.returncode == 0, (name, text, res.stderr)
        got = arrays.get_parameter(name).value
        assert (list(got) if not isinstance(got, str) else got) == want, (name, text, got)
    res = tool('set', target, 'text', '{a: 1}')
    assert res.returncode == 1 and 'is not a parameter value' in res.stderr and 'Traceback' not in res.stderr
    dump = tool('dump', target)
    assert dump.returncode == 0, dump.stderr
    path = tmp_path / 'dump.yaml'
    path.write_text(dump.stdout)
    doc = yaml.safe_load(dump.stdout)
    assert list(doc) == [target] and doc[target]['ros__parameters']['a.b'] == 1
    # the dump applies back to a node of that name and namespace
    node = rclpy.create_node(ARRAYS, namespace='/ns', context=ros_context,
                             parameter_overrides=[], cli_args=['--ros-args', '--params-file', str(path)])
    try:
        node.declare_parameter('i', [0])
        assert list(node.get_parameter('i').value) == [3, 4]
    finally:
        node.destroy_node()
