"""Scenarios: ROS parameter YAML files, checked before anything starts.

A scenario is an ordinary ROS 2 parameter file (``node_name: ros__parameters: {...}``;
``/**`` applies to every node), so ``--params-file`` reads it unchanged. Before a run the
launcher checks it against each node's parameter dataclass: malformed YAML, an unknown node
or parameter, a wrong type, NaN, inf or an out-of-range value is reported with the file and
line, and nothing is started.

Shared facts (parameters declared with ``shared=True``: the course, the camera's mounting,
the axle positions; see ``ssm_common.facts``) have one value for every node that declares
them. A scenario sets them under ``/**``, an override names them without a node
(``--param course.radius=0.6``); a node section or a node-prefixed override of one is
refused with the name to use, and a plan in which two nodes would still disagree is refused.
"""
from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from ssm_common.params import ParameterError, flatten, from_flat, iter_params
from ssm_bringup.graph import PLANT, NodeSpec, param_files, scenario_per_node, share_dir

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
            bundled = p.stem in available() and p.parent == Path('.')
            raise ScenarioError(f'scenario file {p} does not exist' + (
                f'; the bundled scenario is given by name: --scenario {p.stem}' if bundled else
                f'; bundled scenarios: {", ".join(available())}'))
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


def shared_facts(nodes: Iterable[NodeSpec]) -> dict[str, list[str]]:
    """Shared fact name -> the nodes that declare it, in graph order."""
    out: dict[str, list[str]] = {}
    for spec in nodes:
        for p in iter_params(params_class(spec)):
            if p.spec.shared:
                out.setdefault(p.name, []).append(spec.name)
    return out


def _refuse_per_node(where: str, node: str, name: str, shared: Mapping[str, list[str]]) -> None:
    if name in shared:
        raise ScenarioError(f'{where}{node}.{name} is a fact shared by {", ".join(shared[name])}: '
                            f'set it once for all of them, as {name} under /** in a scenario or '
                            f'--param {name}=VALUE (no node prefix)')


def node_defaults(nodes: Iterable[NodeSpec]) -> dict[str, dict[str, Any]]:
    """Each node's own default parameter files (``config/<node>.yaml``), flat, as the node
    reads them first: an edited default file is what the node gets, so it is checked too."""
    out: dict[str, dict[str, Any]] = {}
    for spec in nodes:
        flat: dict[str, Any] = {}
        for path in param_files(spec):
            flat.update(scenario_per_node(path, [spec.name])[spec.name])
        out[spec.name] = flat
    return out


def check(scenario: Scenario, nodes: Iterable[NodeSpec],
          overrides: Mapping[str, Mapping[str, Any]] | None = None,
          defaults: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, Any]:
    """Validate the scenario (plus ``--param`` overrides) for every node.

    ``overrides`` maps a node name, or ``/**`` for shared facts, to ``{dotted name: value}``;
    ``defaults`` the nodes' own default files (``node_defaults``), applied first.
    Returns ``{node name: parameter dataclass instance}`` with defaults, scenario and
    overrides applied, exactly as the nodes will see them.
    """
    nodes = list(nodes)
    by_name = {n.name: n for n in nodes}
    shared = shared_facts(nodes)
    overrides = overrides or {}
    for name in overrides.get(WILDCARD, {}):
        if name not in shared:
            raise ScenarioError(f'--param {name}: not a shared fact{_did_you_mean(name, shared)}; '
                                f'shared facts are {", ".join(sorted(shared))}, other parameters '
                                f'take a node prefix (NODE.{name})')
    for section, flat in scenario.sections.items():
        for name in flat if section != WILDCARD else ():
            _refuse_per_node(f'{scenario.path}:{scenario.lines.get((section, name), 1)}: ',
                             section, name, shared)
    for node, flat in overrides.items():
        for name in flat if node != WILDCARD else ():
            _refuse_per_node('--param ', node, name, shared)
    for section in scenario.sections:
        if section != WILDCARD and section not in by_name:
            line = min(v for (s, _), v in scenario.lines.items() if s == section) if any(
                s == section for s, _ in scenario.lines) else 1
            raise ScenarioError(f'{scenario.path}:{line}: unknown node {section!r}; nodes are '
                                f'{", ".join(by_name)} (or /** for all)')
    result = {}
    for spec in nodes:
        cls = params_class(spec)
        known = {p.name for p in iter_params(cls)}
        values: dict[str, Any] = {k: v for k, v in (defaults or {}).get(spec.name, {}).items()
                                  if k in known}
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
        for name, value in overrides.get(WILDCARD, {}).items():
            if name in known:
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
            # a shared fact is named as the user sets it (course.file), not as one node's
            prefix = '' if str(exc).split(':', 1)[0] in shared else f'{spec.name}.'
            raise ScenarioError(f'{where}{prefix}{exc}') from exc
    for section, flat in scenario.sections.items():
        if section == WILDCARD:
            for name in flat:
                if not any(name in {p.name for p in iter_params(params_class(s))} for s in nodes):
                    line = scenario.lines.get((WILDCARD, name), 1)
                    raise ScenarioError(f'{scenario.path}:{line}: /** parameter {name!r} is not a '
                                        f'parameter of any node')
    for name, owners in shared.items():
        seen = {node: flatten(result[node]).get(name) for node in owners}
        if len({repr(v) for v in seen.values()}) > 1:
            raise ScenarioError(f'{name} is one fact but the nodes would get different values '
                                f'({", ".join(f"{n}: {v!r}" for n, v in seen.items())}; their '
                                f'default files config/<node>.yaml disagree); make the defaults '
                                f'agree, or set it once under /** or with --param {name}=VALUE')
    return result


def _did_you_mean(name: str, known: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest known names, or ''."""
    close = difflib.get_close_matches(name, sorted(known), n=2, cutoff=0.75)
    return f' (did you mean {" or ".join(repr(c) for c in close)}?)' if close else ''


def _locate(scenario: Scenario, section: str, message: str,
            overrides: Mapping[str, Mapping[str, Any]]) -> str:
    """Where the value named at the start of ``message`` came from, as an error prefix."""
    name = message.split(':', 1)[0]
    if name in overrides.get(section, {}) or name in overrides.get(WILDCARD, {}):
        # the command line wins over the scenario (a shared fact is set there without a node)
        return 'command line (--param or a run option): '
    for sec in (section, WILDCARD):
        if (sec, name) in scenario.lines:
            return f'{scenario.path}:{scenario.lines[(sec, name)]}: '
    return ''


def parse_override(text: str, node_names: Iterable[str],
                   shared: Iterable[str] = ()) -> tuple[str, str, Any]:
    """Split ``NODE.NAME=VALUE`` (VALUE in YAML syntax) into its parts.

    A shared fact is given without a node (``course.radius=0.6``, or ``/**.course.radius``)
    and comes back with the node ``/**``.
    """
    names, shared = list(node_names), set(shared)
    lhs, sep, rhs = text.partition('=')
    if lhs.startswith(WILDCARD + '.'):
        lhs = lhs[len(WILDCARD) + 1:]
        if lhs not in shared:
            raise ScenarioError(f'--param {text!r}: {lhs!r} is not a shared fact; shared facts are '
                                f'{", ".join(sorted(shared))}')
    node, dot, pname = lhs.partition('.')
    if sep and lhs in shared and node not in names:
        node, pname = WILDCARD, lhs
    elif not sep or not dot or not pname:
        raise ScenarioError(f'--param {text!r}: expected NODE.NAME=VALUE (e.g. controller.kp=0.8) '
                            f'or SHARED_FACT=VALUE (e.g. course.radius=0.6)')
    elif node not in names:
        raise ScenarioError(f'--param {text!r}: unknown node {node!r}; nodes are {", ".join(names)}'
                            f', or a shared fact without a node: {", ".join(sorted(shared))}')
    try:
        value = yaml.safe_load(rhs)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'--param {text!r}: value is not valid YAML: {exc}') from exc
    return node, pname, value


def run_overrides(nodes: Iterable[NodeSpec], params: Iterable[str], *, duration: float | None = None,
                  laps: int | None = None, seed: int | None = None) -> dict[str, dict[str, Any]]:
    """The overrides of a run: ``--param`` texts, then the run options (``--duration`` or
    ``--laps`` on the plant, ``--seed`` on every node that has a seed); ``/**`` holds the
    shared facts. Used by the launcher and the headless loop alike."""
    nodes = list(nodes)
    names = [n.name for n in nodes]
    overrides: dict[str, dict[str, Any]] = {n: {} for n in names + [WILDCARD]}
    shared = shared_facts(nodes)
    for text in params:
        node, pname, value = parse_override(text, names, shared)
        overrides[node][pname] = value
    plant = overrides[PLANT]
    if duration is not None:
        plant['sim.duration'], plant['sim.laps'] = duration, 0
    if laps is not None:
        plant['sim.laps'], plant['sim.duration'] = laps, 0.0
    if seed is not None:
        for spec in nodes:
            if 'seed' in {p.name for p in iter_params(params_class(spec))}:
                overrides[spec.name]['seed'] = seed
    return overrides


def as_ros_overrides(values: Any, defaults: Any) -> dict[str, Any]:
    """Parameters of a dataclass instance that differ from its class defaults."""
    now, base = flatten(values), flatten(defaults)
    return {k: v for k, v in now.items() if v != base.get(k)}
