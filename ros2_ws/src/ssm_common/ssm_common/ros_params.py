"""Declare a node's parameters from its core's parameter dataclass (see ``params``).

``declare_params(node, Cls)`` declares every field of ``Cls`` once, with a
``ParameterDescriptor`` (description with unit, numeric range, read-only unless the field
is dynamic), takes the values given by ``--params-file`` / ``-p``, validates them with the
core's rules (types, ranges, NaN and inf refused) and returns the frozen dataclass.
``watch_params`` refuses bad run-time changes with the reason and keeps the old value.
"""
from __future__ import annotations

import math
import sys
from typing import Any, Callable

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from ssm_common.params import FlatParam, ParameterError, check_value, flatten, from_flat, iter_params

_PTYPE = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
}
_ARRAY_PTYPE = {
    float: Parameter.Type.DOUBLE_ARRAY,
    int: Parameter.Type.INTEGER_ARRAY,
    str: Parameter.Type.STRING_ARRAY,
    bool: Parameter.Type.BOOL_ARRAY,
}


def _ptype(p: FlatParam) -> Parameter.Type:
    if isinstance(p.type, tuple):
        return _ARRAY_PTYPE[p.type[1]]
    return _PTYPE[p.type]


def descriptor(p: FlatParam) -> ParameterDescriptor:
    """The ROS descriptor of one parameter: description, unit, range, read-only flag."""
    s = p.spec
    d = ParameterDescriptor()
    d.name = p.name
    d.type = _ptype(p).value
    d.description = f'{s.description} [{s.unit}]'
    d.read_only = not s.dynamic
    if s.choices:
        d.additional_constraints = 'one of: ' + ', '.join(s.choices)
    if (s.low is not None or s.high is not None) and not isinstance(p.type, tuple):
        if p.type is float:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(-math.inf if s.low is None else s.low),
                to_value=float(math.inf if s.high is None else s.high), step=0.0)]
        elif p.type is int:
            d.integer_range = [IntegerRange(
                from_value=int(-(2 ** 62) if s.low is None else s.low),
                to_value=int(2 ** 62 if s.high is None else s.high), step=1)]
    return d


def _override(node: Node, p: FlatParam) -> Any:
    """The value given on the command line / params file, or the default."""
    overrides = getattr(node, '_parameter_overrides', {})  # rclpy keeps them here
    given = overrides.get(p.name)
    if given is None:
        return p.default
    if given.type_ == Parameter.Type.NOT_SET:
        # ROS gives an empty YAML list ([]) no type: for a list parameter it means "empty"
        return () if isinstance(p.type, tuple) else p.default
    return given.value


def declare_params(node: Node, cls: type) -> Any:
    """Declare all parameters of ``cls`` on ``node`` and return the validated instance.

    Raises:
        ParameterError: a value is of the wrong type, non-finite or out of range; the message
            names the parameter and the allowed values.
    """
    values: dict[str, Any] = {}
    known = {p.name for p in iter_params(cls)}
    unknown = sorted(set(getattr(node, '_parameter_overrides', {})) - known - {'use_sim_time'})
    if unknown:
        # not an error: a '/**' section of a scenario legitimately carries other nodes' names
        node.get_logger().warning(f'ignoring parameters this node does not have: {", ".join(unknown)}')
    for p in iter_params(cls):
        raw = _override(node, p)
        if p.type is float and isinstance(raw, int) and not isinstance(raw, bool):
            raw = float(raw)  # YAML '2' for a float parameter means 2.0
        if isinstance(p.type, tuple) and isinstance(raw, (list, tuple)) and p.type[1] is float:
            raw = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in raw]
        value = check_value(p, raw)
        if isinstance(p.type, tuple) and len(value) == 0:
            # an empty list has no element type for rclpy: declare the type explicitly
            node.declare_parameter(p.name, _ptype(p), descriptor(p), ignore_override=True)
        else:
            node.declare_parameter(p.name, list(value) if isinstance(value, tuple) else value,
                                   descriptor(p), ignore_override=True)
        values[p.name] = value
    return from_flat(cls, values)


def watch_params(node: Node, current: Callable[[], Any], apply: Callable[[Any], None]) -> None:
    """Validate run-time parameter changes and hand the new dataclass to ``apply``.

    ``current()`` returns the node's present parameter dataclass. A change is refused
    (old value kept, reason returned to the caller of ``set_parameters``) when the value
    is invalid or the combination fails the dataclass's own ``check()``.
    """

    def on_set(params: list[Parameter]) -> SetParametersResult:
        now = current()
        specs = {p.name: p for p in iter_params(type(now))}
        changes = {}
        try:
            for prm in params:
                if prm.name not in specs:
                    continue
                value = prm.value
                if hasattr(value, 'tolist'):  # rclpy hands arrays over as array.array
                    value = value.tolist()
                if specs[prm.name].type is float and isinstance(value, int) and not isinstance(value, bool):
                    value = float(value)
                changes[prm.name] = check_value(specs[prm.name], value)
            if changes:
                values = flatten(now)
                values.update(changes)
                new = from_flat(type(now), values)
                apply(new)
        except (ParameterError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)


def exit_on_parameter_error(node_name: str, exc: Exception) -> None:
    """Print one line naming the bad parameter and exit with code 2."""
    print(f'[{node_name}] parameter error: {exc}', file=sys.stderr)
    raise SystemExit(2)
