"""The node graph description (config/graph.yaml), shared by the launcher and launch file.

``load_graph()`` returns the nodes to start; ``plant_wiring(nodes)`` the parameters that
tie the plant to them (which nodes it waits for before sim time starts, which progress
topics hold lockstep back). Both ``./scripts/run`` and ``ros2 launch ssm_vehicle_sim
ssm.launch.py`` call these functions, so they start the same graph.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import yaml

from ssm_common.params import flat_params, nested

PLANT = 'vehicle_sim'
_HERE = Path(__file__).resolve().parent


class GraphError(ValueError):
    """graph.yaml is malformed or names something that does not exist."""


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph (see config/graph.yaml for the meaning of each field)."""

    name: str
    package: str
    executable: str
    params: tuple[str, ...]
    params_class: str
    follower: str = ''
    optional: str = ''


def share_dir(package: str) -> Path:
    """The package's share directory (installed), via the ament index."""
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory(package))


def graph_file() -> Path:
    """Path of graph.yaml: the installed copy, else the source tree's."""
    try:
        return share_dir('ssm_bringup') / 'config' / 'graph.yaml'
    except Exception:  # noqa: BLE001 - not installed: running from the source tree
        return _HERE.parent / 'config' / 'graph.yaml'


def load_graph(path: str | os.PathLike | None = None) -> list[NodeSpec]:
    """All nodes of graph.yaml, in start order."""
    path = Path(path) if path else graph_file()
    try:
        data = yaml.safe_load(path.read_text())
        nodes = [NodeSpec(name=n['name'], package=n['package'], executable=n['executable'],
                          params=tuple(n.get('params', ())), params_class=n['params_class'],
                          follower=n.get('follower', ''), optional=n.get('optional', ''))
                 for n in data['nodes']]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise GraphError(f'{path}: cannot read the node graph: {exc}') from exc
    names = [n.name for n in nodes]
    if PLANT not in names or len(set(names)) != len(names):
        raise GraphError(f'{path}: node names must be unique and include {PLANT!r}; got {names}')
    return nodes


def select(nodes: Iterable[NodeSpec], options: Iterable[str] = ()) -> list[NodeSpec]:
    """The nodes to start: all mandatory ones plus the optional ones whose option is on."""
    on = set(options)
    return [n for n in nodes if not n.optional or n.optional in on]


def plant_wiring(nodes: Iterable[NodeSpec]) -> dict[str, list[str]]:
    """Plant parameters that make it wait for the other nodes and follow their progress."""
    nodes = list(nodes)
    return {
        'ros.wait_for_nodes': [n.name for n in nodes if n.name != PLANT],
        'ros.followers': [n.follower for n in nodes if n.follower],
    }


def param_files(node: NodeSpec) -> list[Path]:
    """Absolute paths of the node's default parameter files."""
    base = share_dir(node.package)
    return [base / p for p in node.params]



def write_params_file(path: Path, values: dict[str, dict[str, object]]) -> Path:
    """Write ``{node: {dotted name: value}}`` as a nested ROS 2 parameter file at ``path``.

    Give it last on a node's command line for its values to win over the earlier files.
    """
    doc = {node: {'ros__parameters': nested(flat)} for node, flat in values.items() if flat}
    path.write_text(yaml.safe_dump(doc, sort_keys=True))
    return path



def scenario_per_node(scenario: Path, nodes: Iterable[str]) -> dict[str, dict[str, object]]:
    """The scenario's parameters for each node, as ``{node: {dotted name: value}}``: its
    ``/**`` section with the node's own section over it.

    Written out per node (``write_params_file``) this gives the precedence a reader of the
    scenario expects. Passed as it is, rcl would apply a ``/**`` section after the node
    sections of files before it (it merges the files by section, in order of first
    appearance), so ``/**`` would beat both the node's own section and the launcher's
    overrides given after the scenario.

    Raises:
        GraphError: the file is not a mapping of sections to ``ros__parameters``.
    """
    try:
        doc = yaml.safe_load(scenario.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise GraphError(f'{scenario}: cannot read the scenario ({exc})') from exc
    if not isinstance(doc, dict):
        raise GraphError(f'{scenario}: a scenario is a mapping of node names to ros__parameters')

    def section(name: str) -> dict[str, object]:
        body = doc.get(name) or {}
        params = body.get('ros__parameters') if isinstance(body, dict) else None
        if params is None and body:
            raise GraphError(f'{scenario}: section {name!r} has no ros__parameters')
        return flat_params(params or {})

    wildcard = section('/**')
    return {node: {**wildcard, **section(node)} for node in nodes}
