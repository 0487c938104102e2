"""The names a sweep spec may use for a parameter, and what each one sets.

Every key of a spec (``grid``, ``together``, ``set``) is resolved here and nowhere else, so
that the names stay those of ``./scripts/run --param``:

* ``NODE.PARAM`` (``controller.rear_ratio``, ``vehicle_sim.motor.no_load_speed``): one
  parameter of one node of the graph, with that parameter's declared range;
* a *shared fact*'s own name, without a node (``look_ahead``, the arm length L that camera
  and controller both hold; ``camera_height``, ``vehicle.l_f``, ``course.radius``; see
  ``ssm_common.facts``): set once under ``/**`` for every node that declares it;
* a *derived* key (``DERIVED``): ``top_speed`` [m/s] is the motor's no-load ground speed at
  full duty, V = N_f 2 pi r_tire / (60 n_d) (``VehicleSimParams.top_speed``), so it sets
  ``vehicle_sim.motor.no_load_speed`` = 60 n_d V / (2 pi r_tire) and starts the car at that
  speed (``vehicle_sim.initial.speed`` = V): the only way past the stock motor's 2.2 m/s.

The rest of the package calls only ``lookup`` and ``overrides_for``.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from ssm_bringup import graph as graph_desc
from ssm_bringup import scenario as scn
from ssm_common.params import FlatParam, iter_params
from ssm_sweep.errors import SpecError


@dataclass(frozen=True)
class Key:
    """One spec key: what it is called, its unit and range, and the node parameters it sets.

    Attributes:
        name: the name in the spec (``controller.rear_ratio``, ``look_ahead``).
        unit: SI unit (``-`` dimensionless). low, high: inclusive range (None: unbounded).
        integer: the value must be a whole number.
        targets: ``(node, dotted parameter)`` pairs it writes.
        derived: True for ``DERIVED`` keys (value converted by ``overrides_for``).
    """

    name: str
    unit: str
    low: float | None
    high: float | None
    integer: bool
    targets: tuple[tuple[str, str], ...]
    derived: bool = False

    def range_text(self) -> str:
        lo = '-inf' if self.low is None else f'{self.low:g}'
        hi = 'inf' if self.high is None else f'{self.high:g}'
        unit = '' if self.unit in ('', '-') else f' {self.unit}'
        return f'[{lo}, {hi}]{unit}'

    def check(self, value: Any) -> float | int:
        """The value as a number in range, or ``SpecError`` naming the allowed values."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SpecError(f'{self.name}: {value!r} is not a number; a sweep axis needs numbers '
                            f'in {self.range_text()}')
        if not math.isfinite(value):
            raise SpecError(f'{self.name}: {value!r} is not finite; allowed {self.range_text()}')
        if self.integer:
            if not float(value).is_integer():
                raise SpecError(f'{self.name}: {value!r} is not a whole number; allowed '
                                f'{self.range_text()}')
            value = int(value)
        if (self.low is not None and value < self.low) or (self.high is not None and value > self.high):
            raise SpecError(f'{self.name}: {value!r} is out of range; allowed {self.range_text()}')
        return value


#: derived keys: spec name -> (unit, low, high, the node parameters it writes)
DERIVED: dict[str, tuple[str, float, float, tuple[str, ...]]] = {
    'top_speed': ('m/s', 0.1, 20.0, ('vehicle_sim.motor.no_load_speed', 'vehicle_sim.initial.speed')),
}


def _node_params() -> dict[str, tuple[str, FlatParam]]:
    """Spec name -> (node or ``/**``, FlatParam) for every parameter of every graph node:
    ``NODE.PARAM``, or the bare name of a shared fact."""
    out = {}
    for spec in graph_desc.select(graph_desc.load_graph(), ['record']):
        for p in iter_params(scn.params_class(spec)):
            if p.spec.shared:
                out[p.name] = (scn.WILDCARD, p)
            else:
                out[f'{spec.name}.{p.name}'] = (spec.name, p)
    return out


_CACHE: dict[str, Key] = {}


def known() -> dict[str, Key]:
    """Every key a spec may use, by name."""
    if _CACHE:
        return _CACHE
    for name, (node, p) in _node_params().items():
        if p.type in (int, float):
            _CACHE[name] = Key(name, p.spec.unit, p.spec.low, p.spec.high, p.type is int,
                               ((node, p.name),))
    for name, (unit, low, high, targets) in DERIVED.items():
        _CACHE[name] = Key(name, unit, low, high, False,
                           tuple(tuple(t.split('.', 1)) for t in targets),  # type: ignore[misc]
                           derived=True)
    return _CACHE


def lookup(name: str) -> Key:
    """The key called ``name``, or ``SpecError`` with the closest names."""
    keys = known()
    if name in keys:
        return keys[name]
    close = difflib.get_close_matches(name, sorted(keys), n=2, cutoff=0.6)
    hint = f' (did you mean {" or ".join(repr(c) for c in close)}?)' if close else ''
    raise SpecError(f'unknown parameter {name!r}{hint}; keys are NODE.PARAM as for --param '
                    f'(e.g. controller.rear_ratio), a shared fact\'s own name (e.g. look_ahead) '
                    f'or {", ".join(DERIVED)}')


def overrides_for(values: Mapping[str, Any], base: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{node or /**: {param: value}}`` for a point's ``{spec key: value}``.

    ``base`` is the scenario's resolved ``{node: params}`` without the point; a derived key
    reads the geometry it needs from the point's own values first, then from ``base``.
    """
    out: dict[str, dict[str, Any]] = {}
    derived = []
    for name, value in values.items():
        key = lookup(name)
        if key.derived:
            derived.append((key, value))
            continue
        for node, pname in key.targets:
            out.setdefault(node, {})[pname] = value
    for key, value in derived:
        if key.name == 'top_speed':
            plant = out.get(graph_desc.PLANT, {})
            vp = base[graph_desc.PLANT]
            gear = plant.get('motor.gear_ratio', vp.motor.gear_ratio)
            radius = plant.get('vehicle.tyre_radius', vp.vehicle.tyre_radius)
            target = out.setdefault(graph_desc.PLANT, {})
            target['motor.no_load_speed'] = 60.0 * gear * float(value) / (2.0 * math.pi * radius)
            target['initial.speed'] = float(value)
    return out


def axis_label(name: str) -> str:
    """``name [unit]`` for a plot axis."""
    unit = lookup(name).unit
    return name if unit in ('', '-') else f'{name} [{unit}]'


def speed_axes(names: Iterable[str]) -> list[str]:
    """The keys among ``names`` that set a speed (for the critical-speed plot)."""
    speedy = {'top_speed', 'vehicle_sim.initial.speed', 'vehicle_sim.motor.no_load_speed',
              'vehicle_sim.motor.drive_duty'}
    return [n for n in names if n in speedy]
