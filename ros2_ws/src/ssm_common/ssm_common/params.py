"""Typed parameter sets: one frozen dataclass per node, declared once.

Every ROS parameter of ssm-sim is a field of a frozen dataclass created with
:func:`param`, which records its description, unit, allowed range and whether it may
change while the node runs. From that single declaration come

* the core's typed, validated configuration (``from_flat`` / ``validate``),
* the node's ``ParameterDescriptor`` s (``ssm_common.ros_params``),
* the README's parameter tables and the YAML-defaults test (``flatten_defaults``).

Nested dataclasses become dotted ROS names: field ``tyre`` of type ``TyreParams`` with
field ``mu_s`` is the parameter ``tyre.mu_s``. This module imports no rclpy.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import typing
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from typing import Any, Iterator, Mapping, Sequence


class ParameterError(ValueError):
    """A parameter value is missing, of the wrong type, non-finite or out of range."""


@dataclass(frozen=True)
class ParamSpec:
    """What a parameter means and which values it accepts.

    Attributes:
        description: one sentence for ``ros2 param describe`` and the README.
        unit: SI unit in brackets style without brackets, e.g. ``m``, ``rad``, ``s``; ``-``
            for dimensionless.
        low: smallest allowed value (numbers only), inclusive.
        high: largest allowed value (numbers only), inclusive.
        choices: allowed values (strings only).
        dynamic: whether the node accepts a change while it runs.
        shared: a physical fact that several nodes declare under the same name (course,
            vehicle geometry, camera mounting): set once for all of them (``/**`` in a
            scenario, ``--param NAME=V`` without a node), never per node (``ssm_common.facts``).
    """

    description: str
    unit: str = '-'
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    dynamic: bool = False
    shared: bool = False


def param(default: Any, description: str, *, unit: str = '-', low: float | None = None,
          high: float | None = None, choices: Sequence[str] = (), dynamic: bool = False,
          shared: bool = False) -> Any:
    """Declare a dataclass field as a ROS parameter (see module docstring)."""
    spec = ParamSpec(description, unit, low, high, tuple(choices), dynamic, shared)
    if isinstance(default, (list, tuple)):
        value = tuple(default)
        return field(default_factory=lambda: value, metadata={'ssm': spec})
    return field(default=default, metadata={'ssm': spec})


@dataclass(frozen=True)
class FlatParam:
    """One parameter as ROS sees it: dotted name, Python type, default and spec."""

    name: str
    type: type
    default: Any
    spec: ParamSpec


@functools.lru_cache(maxsize=None)
def _type_hints(cls: type) -> dict[str, Any]:
    """``typing.get_type_hints`` of a parameter class, once per class (it compiles every
    annotation string each call: 1 ms per class, most of a scenario check before)."""
    return typing.get_type_hints(cls)


def _field_type(cls: type, f: dataclasses.Field) -> Any:
    return _type_hints(cls)[f.name]


def iter_params(cls: type, prefix: str = '') -> Iterator[FlatParam]:
    """Yield every parameter of the dataclass ``cls`` (recursing into nested ones)."""
    for f in fields(cls):
        tp = _field_type(cls, f)
        name = prefix + f.name
        if is_dataclass(tp):
            yield from iter_params(tp, name + '.')
            continue
        spec = f.metadata.get('ssm')
        if spec is None:
            raise TypeError(f'{cls.__name__}.{f.name} is not declared with ssm_common.params.param()')
        if f.default is not MISSING:
            default = f.default
        else:
            default = f.default_factory()  # type: ignore[misc]
        base = typing.get_origin(tp) or tp
        if base is tuple:
            args = typing.get_args(tp)
            base = (tuple, args[0] if args else float)
        yield FlatParam(name, base, default, spec)


def flatten_defaults(cls: type) -> dict[str, Any]:
    """Default values of ``cls`` as a flat ``{dotted_name: value}`` mapping."""
    return {p.name: p.default for p in iter_params(cls)}


def flatten(obj: Any, prefix: str = '') -> dict[str, Any]:
    """Values of a parameter dataclass instance as ``{dotted_name: value}``."""
    out: dict[str, Any] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        if is_dataclass(value):
            out.update(flatten(value, prefix + f.name + '.'))
        else:
            out[prefix + f.name] = value
    return out


def check_value(p: FlatParam, value: Any) -> Any:
    """Return ``value`` converted to the parameter's type, or raise ParameterError.

    Integers are accepted for float parameters; bools are not numbers here; NaN and inf
    are refused everywhere.
    """
    name, spec = p.name, p.spec
    if isinstance(p.type, tuple):  # a sequence parameter
        elem = p.type[1]
        if not isinstance(value, (list, tuple)):
            raise ParameterError(f'{name}: expected a list of {elem.__name__}, got {value!r}')
        return tuple(check_value(FlatParam(f'{name}[{i}]', elem, None, spec), v)
                     for i, v in enumerate(value))
    if p.type is bool:
        if not isinstance(value, bool):
            raise ParameterError(f'{name}: expected true or false, got {value!r}')
        return value
    if p.type in (int, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            unit = '' if spec.unit in ('', '-') else f' [{spec.unit}]'
            raise ParameterError(f'{name}: expected a number{unit}, got {value!r}')
        if p.type is int and not isinstance(value, int):
            if not float(value).is_integer():
                raise ParameterError(f'{name}: expected an integer, got {value!r}')
            value = int(value)
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f'{name}: {value!r} is not a finite number; allowed range is '
                                 f'{_range_text(spec)}')
        value = p.type(value)
        if (spec.low is not None and value < spec.low) or (spec.high is not None and value > spec.high):
            raise ParameterError(f'{name}: {value!r} is out of range; allowed range is {_range_text(spec)}')
        return value
    if p.type is str:
        if not isinstance(value, str):
            raise ParameterError(f'{name}: expected a string, got {value!r}')
        if spec.choices and value not in spec.choices:
            raise ParameterError(f'{name}: {value!r} is not one of {", ".join(spec.choices)}')
        return value
    raise TypeError(f'{name}: unsupported parameter type {p.type!r}')


def _bounds_text(spec: ParamSpec) -> str:
    lo = '-inf' if spec.low is None else f'{spec.low:g}'
    hi = 'inf' if spec.high is None else f'{spec.high:g}'
    return f'[{lo}, {hi}]'


def _range_text(spec: ParamSpec) -> str:
    unit = '' if spec.unit in ('', '-') else f' {spec.unit}'  # '-': dimensionless
    return f'{_bounds_text(spec)}{unit}'


def from_flat(cls: type, values: Mapping[str, Any], *, strict: bool = True, prefix: str = '') -> Any:
    """Build ``cls`` from a flat ``{dotted_name: value}`` mapping, validating each value.

    Missing names take their defaults. With ``strict``, a name that is not a parameter of
    ``cls`` is an error naming the closest valid names.
    """
    known = {p.name for p in iter_params(cls)}
    if strict:
        unknown = sorted(set(values) - known)
        if unknown:
            raise ParameterError(f'unknown parameter {unknown[0]!r}; known parameters: '
                                 f'{", ".join(sorted(known))}')
    return _build(cls, values, prefix)


def _build(cls: type, values: Mapping[str, Any], prefix: str) -> Any:
    kwargs = {}
    for f in fields(cls):
        tp = _field_type(cls, f)
        name = prefix + f.name
        if is_dataclass(tp):
            kwargs[f.name] = _build(tp, values, name + '.')
            continue
        if name in values:
            p = next(q for q in iter_params(cls, prefix) if q.name == name)
            kwargs[f.name] = check_value(p, values[name])
    obj = cls(**kwargs)
    post = getattr(obj, 'check', None)
    if callable(post):
        post()
    return obj


def replace_flat(obj: Any, changes: Mapping[str, Any]) -> Any:
    """Return a copy of ``obj`` with some dotted parameters changed (validated)."""
    values = flatten(obj)
    values.update(changes)
    return from_flat(type(obj), values)


def spec_table(cls: type) -> list[tuple[str, str, str, str, str]]:
    """Rows ``(name, default, range, unit, description)`` for documentation."""
    rows = []
    for p in iter_params(cls):
        s = p.spec
        if s.choices:
            rng = ' / '.join(s.choices)
        elif s.low is not None or s.high is not None:
            rng = _bounds_text(s)
        else:
            rng = ''
        rows.append((p.name, repr(p.default) if isinstance(p.default, str) else str(p.default),
                     rng, s.unit, s.description + (' (dynamic)' if s.dynamic else '')
                     + (' (shared: set once for every node)' if s.shared else '')))
    return rows

def nested(flat: dict[str, object]) -> dict[str, object]:
    """``{'sim.laps': 1}`` -> ``{'sim': {'laps': 1}}`` (tuples as lists), for a parameter file.

    The nesting matters: rcl's parameter-file parser keeps a dotted key (``sim.laps: 1``)
    apart from the same parameter written nested (``sim: {laps: 2}``), and a nested value
    of an earlier file then wins over the dotted one of a later file. The packages' defaults
    and the scenarios are nested, so a file whose values must win over them is too.
    """
    doc: dict[str, object] = {}
    names = set(flat)
    for key, value in flat.items():
        value = list(value) if isinstance(value, tuple) else value
        parts = key.split('.')
        if any('.'.join(parts[:i]) in names for i in range(1, len(parts))):
            doc[key] = value  # 'a.b' beside 'a' (ROS allows both): only a dotted key can say it
            continue
        *parents, leaf = parts
        node = doc
        for part in parents:
            node = node.setdefault(part, {})  # type: ignore[assignment]
        node[leaf] = value  # type: ignore[index]
    return doc


def flat_params(doc: dict[str, object], prefix: str = '') -> dict[str, object]:
    """``{'sim': {'laps': 1}}`` (or ``{'sim.laps': 1}``) -> ``{'sim.laps': 1}``."""
    out: dict[str, object] = {}
    for key, value in doc.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(flat_params(value, name + '.'))
        else:
            out[name] = value
    return out
