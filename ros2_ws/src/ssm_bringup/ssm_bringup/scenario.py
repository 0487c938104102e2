"""Scenarios: ROS parameter YAML files, checked before anything starts.

A scenario is an ordinary ROS 2 parameter file (``node_name: ros__parameters: {...}``;
``/**`` applies to every node), so ``--params-file`` reads it unchanged. Before a run the
launcher checks it against each node's parameter dataclass: malformed YAML, an unknown node
or parameter, a wrong type, NaN, inf or an out-of-range value is reported with the file and
line, and nothing is started.
"""
from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from ssm_common.params import ParameterError, flatten, from_flat, iter_params
from ssm_bringup.graph import NodeSpec, share_dir

WILDCARD = '/**'


class ScenarioError(ValueError):
    """A scenario file or an override is invalid; the message names file, line and choices."""


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario: its file and flat parameter values per node section."""

    path: Path
    sections: dict[str, dict[str, Any]]   # node name or '/**' -> {dotted name: value}
    lines: dict[tuple[str, str], int]     # (section, dotted name) -> 1-based line
    description: str


def scenario_dir() -> Path:
    """Folder of the bundled scenarios (installed share dir of ssm_vehicle_sim)."""
    return share_dir('ssm_bringup') / 'config' / 'scenarios'


def available() -> list[str]:
    """Names of the bundled scenarios."""
    return sorted(p.stem for p in scenario_dir().glob('*.yaml'))


def resolve(name_or_path: str) -> Path:
    """Path of a scenario given by bundled name or by file path."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise ScenarioError(f'scenario file {p} does not exist')
        return p.resolve()
    candidate = scenario_dir() / f'{name_or_path}.yaml'
    if not candidate.is_file():
        raise ScenarioError(f'unknown scenario {name_or_path!r}; choose one of: '
                            f'{", ".join(available())} (or give a path to a .yaml file)')
    return candidate


def _flatten_node(node: yaml.Node, prefix: str, out: dict, lines: dict, section: str, path: Path):
    if not isinstance(node, yaml.MappingNode):
        raise ScenarioError(f'{path}:{node.start_mark.line + 1}: expected a mapping of parameters')
    for key_node, value_node in node.value:
        name = prefix + str(key_node.value)
        if isinstance(value_node, yaml.MappingNode):
            _flatten_node(value_node, name + '.', out, lines, section, path)
            continue
        out[name] = yaml.safe_load(yaml.serialize(value_node))
        lines[(section, name)] = key_node.start_mark.line + 1


def load(path: Path) -> Scenario:
    """Parse a scenario file (syntax and layout only; see ``check`` for values)."""
    try:
        text = path.read_text()
        root = yaml.compose(text)
    except OSError as exc:
        raise ScenarioError(f'{path}: cannot read: {exc.strerror}') from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f':{mark.line + 1}' if mark else ''
        raise ScenarioError(f'{path}{where}: malformed YAML: {getattr(exc, "problem", exc)}') from exc
    sections: dict[str, dict[str, Any]] = {}
    lines: dict[tuple[str, str], int] = {}
    if root is None:
        return Scenario(path, sections, lines, '')
    if not isinstance(root, yaml.MappingNode):
        raise ScenarioError(f'{path}:1: a scenario is a mapping of node names to ros__parameters')
    for key_node, value_node in root.value:
        section = str(key_node.value)
        line = key_node.start_mark.line + 1
        if not isinstance(value_node, yaml.MappingNode) or [k.value for k, _ in value_node.value] != ['ros__parameters']:
            raise ScenarioError(f'{path}:{line}: section {section!r} must contain exactly one key, '
                                f'ros__parameters')
        flat: dict[str, Any] = {}
        _flatten_node(value_node.value[0][1], '', flat, lines, section, path)
        sections[section] = flat
    description = ''
    for raw in text.splitlines():
        if raw.startswith('#'):
            description = raw.lstrip('# ').strip()
            break
    return Scenario(path, sections, lines, description)


def params_class(spec: NodeSpec) -> type:
    """The parameter dataclass of a graph node."""
    module, _, cls = spec.params_class.partition(':')
    return getattr(importlib.import_module(module), cls)


def check(scenario: Scenario, nodes: Iterable[NodeSpec],
          overrides: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, Any]:
    """Validate the scenario (plus ``--param`` overrides) for every node.

    Returns ``{node name: parameter dataclass instance}`` with defaults, scenario and
    overrides applied, exactly as the nodes will see them.
    """
    nodes = list(nodes)
    by_name = {n.name: n for n in nodes}
    for section in scenario.sections:
        if section != WILDCARD and section not in by_name:
            line = min(v for (s, _), v in scenario.lines.items() if s == section) if any(
                s == section for s, _ in scenario.lines) else 1
            raise ScenarioError(f'{scenario.path}:{line}: unknown node {section!r}; nodes are '
                                f'{", ".join(by_name)} (or /** for all)')
    result = {}
    overrides = overrides or {}
    for spec in nodes:
        cls = params_class(spec)
        known = {p.name for p in iter_params(cls)}
        values: dict[str, Any] = {}
        for name, value in scenario.sections.get(WILDCARD, {}).items():
            if name in known:
                values[name] = value
        for name, value in scenario.sections.get(spec.name, {}).items():
            if name not in known:
                line = scenario.lines.get((spec.name, name), 1)
                raise ScenarioError(f'{scenario.path}:{line}: unknown parameter {name!r} of node '
                                    f'{spec.name}{_did_you_mean(name, known)}; see the README '
                                    f'parameter table for {spec.name}')
            values[name] = value
        for name, value in overrides.get(spec.name, {}).items():
            if name not in known:
                raise ScenarioError(f'--param {spec.name}.{name}: unknown parameter'
                                    f'{_did_you_mean(name, known)}; '
                                    f'{spec.name} has: {", ".join(sorted(known))}')
            values[name] = value
        try:
            result[spec.name] = from_flat(cls, values)
        except ParameterError as exc:
            where = _locate(scenario, spec.name, str(exc), overrides)
            raise ScenarioError(f'{where}{spec.name}.{exc}') from exc
    for section, flat in scenario.sections.items():
        if section == WILDCARD:
            for name in flat:
                if not any(name in {p.name for p in iter_params(params_class(s))} for s in nodes):
                    line = scenario.lines.get((WILDCARD, name), 1)
                    raise ScenarioError(f'{scenario.path}:{line}: /** parameter {name!r} is not a '
                                        f'parameter of any node')
    return result


def _did_you_mean(name: str, known: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest known names, or ''."""
    close = difflib.get_close_matches(name, sorted(known), n=2, cutoff=0.75)
    return f' (did you mean {" or ".join(repr(c) for c in close)}?)' if close else ''


def _locate(scenario: Scenario, section: str, message: str,
            overrides: Mapping[str, Mapping[str, Any]]) -> str:
    """Where the value named at the start of ``message`` came from, as an error prefix."""
    name = message.split(':', 1)[0]
    if name in overrides.get(section, {}):  # the command line wins over the scenario
        return 'command line (--param or a run option): '
    for sec in (section, WILDCARD):
        if (sec, name) in scenario.lines:
            return f'{scenario.path}:{scenario.lines[(sec, name)]}: '
    return ''


def parse_override(text: str, node_names: Iterable[str]) -> tuple[str, str, Any]:
    """Split ``NODE.NAME=VALUE`` (VALUE in YAML syntax) into its parts."""
    names = list(node_names)
    lhs, sep, rhs = text.partition('=')
    node, dot, pname = lhs.partition('.')
    if not sep or not dot or not pname:
        raise ScenarioError(f'--param {text!r}: expected NODE.NAME=VALUE, e.g. controller.kp=0.8')
    if node not in names:
        raise ScenarioError(f'--param {text!r}: unknown node {node!r}; nodes are {", ".join(names)}')
    try:
        value = yaml.safe_load(rhs)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'--param {text!r}: value is not valid YAML: {exc}') from exc
    return node, pname, value


def as_ros_overrides(values: Any, defaults: Any) -> dict[str, Any]:
    """Parameters of a dataclass instance that differ from its class defaults."""
    now, base = flatten(values), flatten(defaults)
    return {k: v for k, v in now.items() if v != base.get(k)}
