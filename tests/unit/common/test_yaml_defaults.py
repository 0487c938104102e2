"""Every node's config/<node>.yaml holds exactly its parameter dataclass's defaults.

One test for all nodes of config/graph.yaml: same names, same values, same types, and
nothing else in the file, so the YAML a user edits and the code's defaults cannot drift.
"""
from __future__ import annotations

import pytest
import yaml

from ssm_common.params import flatten_defaults
from ssm_bringup.scenario import params_class
from ssm_vehicle_sim.core.params import flatten_ros_yaml
from ssm_bringup.graph import load_graph, param_files

NODES = load_graph()


def _plain(values):
    return {k: list(v) if isinstance(v, tuple) else v for k, v in values.items()}


@pytest.mark.parametrize('spec', NODES, ids=[n.name for n in NODES])
def test_yaml_equals_dataclass_defaults(spec):
    (path,) = param_files(spec)
    root = yaml.safe_load(path.read_text())
    assert list(root) == [spec.name] and list(root[spec.name]) == ['ros__parameters'], path
    in_yaml = _plain(flatten_ros_yaml(root[spec.name]['ros__parameters']))
    defaults = _plain(flatten_defaults(params_class(spec)))
    assert in_yaml == defaults
    assert {k: type(v) for k, v in in_yaml.items()} == {k: type(v) for k, v in defaults.items()}
