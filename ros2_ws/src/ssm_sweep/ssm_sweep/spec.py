"""A sweep spec: parsed, checked in full before anything runs, expanded into points.

    scenario: high_speed          # bundled scenario name or a file
    duration: 8.0                 # or laps: 3 (exactly one)
    seeds: [1]                    # each point runs once per seed
    set: {controller.kp: 1.0}     # fixed values for every point (optional)
    grid:                         # cartesian axes, in this order
      controller.rear_ratio: [-1.0, -2.0]
    together:                     # zipped axes: the i-th values go together, one axis each
      - {vehicle_sim.motor.drive_duty: [0.5, 1.0], vehicle_sim.initial.speed: [1.0, 2.0]}
    stability: {max_front_error: 0.05}   # the criterion (``criterion.Stability``)
    max_points: 2000              # more points than this need --yes

Points are the product of the axes (``grid`` keys in order, then each ``together`` group) times
the seeds, seeds innermost. Each point is resolved against the scenario exactly as
``./scripts/run`` resolves it (``ssm_bringup.scenario.check``), so an out-of-range value or
a cross-field rule fails here, before the first point starts. A point's id is a hash of its
resolved parameters and seed: the same physics gives the same id in any sweep.
"""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from ssm_bringup import graph as graph_desc
from ssm_bringup import scenario as scn
from ssm_common.params import ParameterError, flatten, from_flat, iter_params
from ssm_sweep import keys
from ssm_sweep.criterion import Stability
from ssm_sweep.errors import SpecError

TOP_LEVEL = ('scenario', 'duration', 'laps', 'seeds', 'set', 'grid', 'together', 'stability',
             'max_points')
MAX_POINTS_DEFAULT = 2000


@dataclass(frozen=True)
class Point:
    """One run of a sweep.

    Attributes:
        index: position in the sweep's order (row of results.csv).
        values: ``{spec key: value}`` of the swept axes.
        seed: the seed of every random source.
        resolved: ``{node: params dataclass}`` as the nodes would get them.
        id: 12 hex digits of SHA-256 over the resolved parameters and the seed.
    """

    index: int
    values: dict[str, Any]
    seed: int
    resolved: dict[str, Any]
    id: str


@dataclass(frozen=True)
class SweepSpec:
    """A checked spec (see module docstring); ``points`` are expanded and resolved."""

    path: Path | None
    raw: dict[str, Any]
    scenario: str
    axes: list[list[str]]          # each axis: the keys it sets (one, or a together group)
    axis_values: list[list[tuple]]  # per axis, its value tuples in order
    seeds: list[int]
    fixed: dict[str, Any]
    stability: Stability
    points: list[Point]

    @property
    def columns(self) -> list[str]:
        """The swept keys, in the order of results.csv."""
        return [k for axis in self.axes for k in axis]


def sweep_dir() -> Path:
    """Folder of the bundled sweeps."""
    return graph_desc.share_dir('ssm_sweep') / 'sweeps'


def available() -> list[str]:
    return sorted(p.stem for p in sweep_dir().glob('*.yaml'))


def resolve_path(name_or_path: str) -> Path:
    """The spec file of a bundled name or a path."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise SpecError(f'sweep spec {p} does not exist')
        return p.resolve()
    candidate = sweep_dir() / f'{name_or_path}.yaml'
    if not candidate.is_file():
        raise SpecError(f'unknown sweep {name_or_path!r}; choose one of: {", ".join(available())} '
                        f'(or give a path to a .yaml file)')
    return candidate


def point_id(resolved: dict[str, Any], seed: int) -> str:
    """Hash of the resolved parameters (every node, every value) and the seed."""
    flat = {node: {k: list(v) if isinstance(v, tuple) else v for k, v in flatten(p).items()}
            for node, p in sorted(resolved.items())}
    text = json.dumps({'params': flat, 'seed': seed}, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def load(name_or_path: str, *, allow_many: bool = False) -> SweepSpec:
    """Parse, check and expand a spec file (``SpecError`` on the first problem)."""
    path = resolve_path(name_or_path)
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise SpecError(f'{path}: cannot read: {exc.strerror}') from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f':{mark.line + 1}' if mark else ''
        raise SpecError(f'{path}{where}: malformed YAML: {getattr(exc, "problem", exc)}') from exc
    return parse(raw, path=path, allow_many=allow_many)


def _mapping(raw: Any, what: str) -> dict[str, Any]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise SpecError(f'{what}: expected a mapping of parameter names to values, got {raw!r}')
    return raw


def _axis(name: str, values: Any) -> list:
    key = keys.lookup(str(name))
    if not isinstance(values, list):
        raise SpecError(f'{name}: an axis is a list of values, got {values!r}')
    if not values:
        raise SpecError(f'{name}: empty axis; give at least one value')
    return [key.check(v) for v in values]


def _stability(raw: Any) -> Stability:
    values = _mapping(raw, 'stability')
    known = [f.name for f in fields(Stability)]
    for name in values:
        if name not in known:
            close = [c for c in known if c.startswith(str(name)[:4])]
            hint = f' (did you mean {close[0]!r}?)' if close else ''
            raise SpecError(f'stability: unknown threshold {name!r}{hint}; thresholds are '
                            f'{", ".join(known)}')
    try:
        return from_flat(Stability, values)
    except ParameterError as exc:
        raise SpecError(f'stability.{exc}') from exc


def parse(raw: Any, *, path: Path | None = None, allow_many: bool = False) -> SweepSpec:
    """Check a spec's mapping and expand it into resolved points."""
    where = f'{path}: ' if path else ''
    try:
        return _parse(raw, path, allow_many)
    except SpecError as exc:
        raise SpecError(f'{where}{exc}') from exc


def _parse(raw: Any, path: Path | None, allow_many: bool) -> SweepSpec:
    if not isinstance(raw, dict):
        raise SpecError(f'a sweep spec is a mapping with keys {", ".join(TOP_LEVEL)}')
    for k in raw:
        if k not in TOP_LEVEL:
            close = [c for c in TOP_LEVEL if c[:3] == str(k)[:3]]
            hint = f' (did you mean {close[0]!r}?)' if close else ''
            raise SpecError(f'unknown key {k!r}{hint}; a spec has {", ".join(TOP_LEVEL)}')
    scenario = str(raw.get('scenario', 'high_speed'))
    if ('duration' in raw) == ('laps' in raw):
        raise SpecError('give exactly one of duration (sim seconds) or laps')
    length: dict[str, Any] = {}
    if 'duration' in raw:
        d = raw['duration']
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not d > 0:
            raise SpecError(f'duration: expected a positive number of seconds, got {d!r}')
        length = {'sim.duration': float(d), 'sim.laps': 0}
    else:
        n = raw['laps']
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise SpecError(f'laps: expected a whole number >= 1, got {n!r}')
        length = {'sim.laps': n, 'sim.duration': 0.0}
    seeds = raw.get('seeds', [0])
    if not isinstance(seeds, list) or not seeds or not all(
            isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2 ** 31 for s in seeds):
        raise SpecError(f'seeds: expected a non-empty list of whole numbers in [0, 2^31), got {seeds!r}')
    if len(set(seeds)) != len(seeds):
        raise SpecError(f'seeds: {seeds!r} repeats a seed')
    fixed = {str(k): keys.lookup(str(k)).check(v) for k, v in _mapping(raw.get('set'), 'set').items()}
    axes: list[list[str]] = []
    axis_values: list[list[tuple]] = []
    for name, values in _mapping(raw.get('grid'), 'grid').items():
        axes.append([str(name)])
        axis_values.append([(v,) for v in _axis(name, values)])
    groups = raw.get('together') or []
    if not isinstance(groups, list):
        raise SpecError('together: expected a list of groups, each a mapping of parameter to values')
    for i, group in enumerate(groups):
        group = _mapping(group, f'together[{i}]')
        if not group:
            raise SpecError(f'together[{i}]: empty group; give two or more parameters')
        cols = {str(k): _axis(k, v) for k, v in group.items()}
        lengths = {k: len(v) for k, v in cols.items()}
        if len(set(lengths.values())) != 1:
            raise SpecError(f'together[{i}]: the lists must have one length, got '
                            f'{", ".join(f"{k}: {n}" for k, n in lengths.items())}')
        axes.append(list(cols))
        axis_values.append(list(zip(*cols.values())))
    seen: dict[str, str] = {}
    for name in [k for axis in axes for k in axis] + list(fixed):
        targets = keys.lookup(name).targets
        for t in targets:
            other = seen.get('.'.join(t))
            if other is not None:
                raise SpecError(f'{name}: sets {".".join(t)}, already set by {other}; a parameter '
                                f'stands in grid, in one together group or in set, once')
            seen['.'.join(t)] = name
    if not axes:
        raise SpecError('no axis: give grid (cartesian axes) or together (zipped axes)')
    stability = _stability(raw.get('stability'))
    max_points = raw.get('max_points', MAX_POINTS_DEFAULT)
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 1:
        raise SpecError(f'max_points: expected a whole number >= 1, got {max_points!r}')
    n_points = len(seeds)
    for vals in axis_values:
        n_points *= len(vals)
    if n_points > max_points and not allow_many:
        raise SpecError(f'{n_points} points exceed max_points = {max_points}; shrink the axes, '
                        f'raise max_points, or pass --yes')
    points = _expand(scenario, length, seeds, fixed, axes, axis_values)
    if stability.skip_laps and 'sim.laps' in length and length['sim.laps'] and \
            length['sim.laps'] <= stability.skip_laps:
        raise SpecError(f'laps: {length["sim.laps"]} leaves no lap after stability.skip_laps = '
                        f'{stability.skip_laps}; run more laps or lower skip_laps')
    return SweepSpec(path, raw, scenario, axes, axis_values, seeds, fixed, stability, points)


class Resolver:
    """Resolves point after point against one scenario as ``headless.resolve_params`` does
    (graph, scenario file and wiring loaded once)."""

    def __init__(self, scenario: str) -> None:
        try:
            self.nodes = graph_desc.select(graph_desc.load_graph(), ['record'])
            self.scenario = scn.load(scn.resolve(scenario))
        except scn.ScenarioError as exc:
            raise SpecError(f'scenario: {exc}') from exc
        self.wiring = graph_desc.plant_wiring(self.nodes)
        self.defaults = scn.node_defaults(self.nodes)
        self.seeded = [n.name for n in self.nodes
                       if 'seed' in {p.name for p in iter_params(scn.params_class(n))}]
        self.base = self.resolve({}, None)

    def resolve(self, overrides: dict[str, dict[str, Any]], seed: int | None) -> dict[str, Any]:
        """``{node: params}`` for ``{node or /**: {param: value}}`` overrides and a seed."""
        o = {name: dict(overrides.get(name, {})) for name in [n.name for n in self.nodes] + [scn.WILDCARD]}
        if seed is not None:
            for name in self.seeded:
                o[name]['seed'] = seed
        o[graph_desc.PLANT].update(self.wiring)
        return scn.check(self.scenario, self.nodes, o, self.defaults)


def _expand(scenario: str, length: dict[str, Any], seeds: list[int], fixed: dict[str, Any],
            axes: list[list[str]], axis_values: list[list[tuple]]) -> list[Point]:
    resolver = Resolver(scenario)
    points: list[Point] = []
    seen: dict[str, Point] = {}
    for combo in itertools.product(*axis_values):
        values = {k: v for axis, vals in zip(axes, combo) for k, v in zip(axis, vals)}
        over = keys.overrides_for({**fixed, **values}, resolver.base)
        over.setdefault(graph_desc.PLANT, {}).update(length)
        for seed in seeds:
            try:
                resolved = resolver.resolve(over, seed)
            except scn.ScenarioError as exc:
                raise SpecError(f'point {_shown(values)}: {exc}') from exc
            pid = point_id(resolved, seed)
            if pid in seen:
                raise SpecError(f'points {_shown(seen[pid].values)} and {_shown(values)} (seed '
                                f'{seed}) resolve to the same parameters; remove the repeat')
            seen[pid] = Point(len(points), values, seed, resolved, pid)
            points.append(seen[pid])
    return points


def resolved_params(resolved: dict[str, Any]):
    """Every FlatParam of every node's parameter class in ``resolved``."""
    for p in resolved.values():
        yield from iter_params(type(p))


def _shown(values: dict[str, Any]) -> str:
    return ', '.join(f'{k}={v}' for k, v in values.items())


def scenario_yaml(resolved: dict[str, Any]) -> str:
    """The point's parameters as a scenario file (values that differ from the defaults,
    shared facts once under ``/**``, the graph's wiring left to the launcher):
    ``./scripts/run --scenario params.yaml`` reruns it."""
    wiring = {'ros.wait_for_nodes', 'ros.followers'}
    shared = {p.name for p in resolved_params(resolved) if p.spec.shared}
    sections: dict[str, dict[str, Any]] = {}
    for node, p in resolved.items():
        for k, v in scn.as_ros_overrides(p, type(p)()).items():
            if k not in wiring:
                sections.setdefault(scn.WILDCARD if k in shared else node, {})[k] = \
                    list(v) if isinstance(v, tuple) else v
    doc: dict[str, Any] = {}
    for node, diff in sections.items():
        nested: dict[str, Any] = {}
        for k, v in sorted(diff.items()):
            d = nested
            *parents, leaf = k.split('.')
            for part in parents:
                d = d.setdefault(part, {})
            d[leaf] = v
        doc[node] = {'ros__parameters': nested}
    return '# resolved parameters of one sweep point (reusable as a scenario)\n' + \
        yaml.safe_dump(doc, sort_keys=True)
