"""``ros2 param`` list / get / set / describe / dump for machines without ros2cli.

    ./scripts/param list /controller
    ./scripts/param get /controller kp
    ./scripts/param set /controller kp 0.8          # VALUE in YAML syntax
    ./scripts/param describe /controller kp
    ./scripts/param dump /controller > controller.yaml

It talks to the node's standard parameter services (rcl_interfaces), as ros2cli does, so it
works with any ROS 2 node. The caller's ``ROS_DOMAIN_ID`` and discovery settings apply.
Exit codes: 0 done; 1 the node is not found within ``--wait`` seconds, a parameter does not
exist, or the node refused a change (its reason is printed); 2 bad command line.
"""
from __future__ import annotations

import argparse
import sys
from typing import Any, Sequence

import yaml

from ssm_common.params import nested

#: rcl_interfaces/msg/ParameterType names, by value
TYPE_NAMES = {0: 'not set', 1: 'bool', 2: 'integer', 3: 'double', 4: 'string', 5: 'byte array',
              6: 'bool array', 7: 'integer array', 8: 'double array', 9: 'string array'}


class ParamToolError(Exception):
    """What went wrong, as one line for stderr (exit code 1)."""


#: ParameterType ids of the typed arrays, for an empty list ([] has no element type)
_ARRAY_TYPES = {6: 'BOOL_ARRAY', 7: 'INTEGER_ARRAY', 8: 'DOUBLE_ARRAY', 9: 'STRING_ARRAY',
                5: 'BYTE_ARRAY'}


def to_parameter(name: str, text: str, type_id: int) -> Any:
    """The rclpy ``Parameter`` for ``name`` from the command line's ``text`` (YAML syntax),
    fitted to the parameter's declared type: ``1`` for a double is 1.0, ``[]`` is an empty
    array of the declared element type, an empty text is the empty string (as ros2cli).

    Raises:
        ParamToolError: not valid YAML, or not a value a ROS parameter can hold.
    """
    from rclpy.parameter import Parameter
    try:
        value = yaml.safe_load(text) if text.strip() else ''
    except yaml.YAMLError as exc:
        raise ParamToolError(f'value {text!r} is not valid YAML ({exc})') from exc
    if value is None:
        value = text  # '~' or 'null': the string, never "undeclare" (NOT_SET)
    if type_id == 3 and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type_id == 8 and isinstance(value, list):
        value = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in value]
    if isinstance(value, list) and not value:
        kind = getattr(Parameter.Type, _ARRAY_TYPES.get(type_id, 'STRING_ARRAY'))
        return Parameter(name, kind, [])
    try:
        return Parameter(name, value=value)
    except TypeError as exc:
        raise ParamToolError(f'value {text!r} is not a parameter value (a bool, integer, double, '
                             f'string, or a list of one of those): {exc}') from exc


class Client:
    """A short-lived node with a parameter client for one remote node."""

    def __init__(self, target: str, wait_s: float) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter_client import AsyncParameterClient

        self.target = target if target.startswith('/') else '/' + target
        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx)
        self.node = rclpy.create_node('ssm_param_tool', context=self._ctx)
        # SingleThreadedExecutor: the events executor's spin_until_future_complete busy-loops
        self._ex = SingleThreadedExecutor(context=self._ctx)
        self._ex.add_node(self.node)
        self.client = AsyncParameterClient(self.node, self.target)
        if not self.client.wait_for_services(timeout_sec=wait_s):
            seen = self._nodes_seen()
            raise ParamToolError(f'node {self.target} not found within {wait_s:g} s (--wait); nodes '
                                 f'seen: {", ".join(seen) or "none"} (same ROS_DOMAIN_ID?)')

    def _nodes_seen(self, settle_s: float = 5.0) -> list[str]:
        """Other nodes in the graph, after up to ``settle_s`` more of discovery if none yet."""
        import time
        end = time.monotonic() + settle_s
        while True:
            seen = sorted(f'{ns.rstrip("/")}/{n}' for n, ns in self.node.get_node_names_and_namespaces()
                          if n != 'ssm_param_tool')
            if seen or time.monotonic() > end:
                return seen
            time.sleep(0.1)

    def call(self, future: Any, what: str) -> Any:
        self._ex.spin_until_future_complete(future, timeout_sec=10.0)
        if not future.done() or future.result() is None:
            raise ParamToolError(f'{self.target} did not answer {what} within 10 s')
        return future.result()

    def names(self) -> list[str]:
        return sorted(self.call(self.client.list_parameters(), 'list_parameters').result.names)

    def values(self, names: Sequence[str]) -> dict[str, Any]:
        from rclpy.parameter import parameter_value_to_python
        known = set(self.names())
        missing = [n for n in names if n not in known]
        if missing:
            raise ParamToolError(f'{self.target} has no parameter {", ".join(missing)}; '
                                 f'`scripts/param list {self.target}` lists them')
        got = self.call(self.client.get_parameters(list(names)), 'get_parameters').values
        return {n: _plain(parameter_value_to_python(v)) for n, v in zip(names, got)}

    def describe(self, name: str) -> Any:
        self.values([name])  # raises if there is no such parameter
        return self.call(self.client.describe_parameters([name]), 'describe_parameters').descriptors[0]

    def set(self, name: str, text: str) -> str | None:
        """Set one parameter from its command-line text; None when accepted, else the reason."""
        param = to_parameter(name, text, self.describe(name).type)
        result = self.call(self.client.set_parameters([param]), 'set_parameters').results[0]
        return None if result.successful else (result.reason or 'refused (no reason given)')

    def close(self) -> None:
        import rclpy
        self.node.destroy_node()
        rclpy.try_shutdown(context=self._ctx)


def _plain(value: Any) -> Any:
    """array.array and numpy values as lists, for printing and YAML."""
    return value.tolist() if hasattr(value, 'tolist') else value


def _inline(value: Any) -> str:
    """One value in YAML flow syntax (what ``set`` takes back)."""
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix('\n...').strip()


def _describe_text(name: str, d: Any) -> str:
    lines = [f'Parameter name: {name}', f'  Type: {TYPE_NAMES.get(d.type, d.type)}']
    if d.description:
        lines.append(f'  Description: {d.description}')
    for r in list(d.floating_point_range) + list(d.integer_range):
        lines.append(f'  Allowed range: [{r.from_value:g}, {r.to_value:g}]'
                     + (f', step {r.step:g}' if r.step else ''))
    if d.additional_constraints:
        lines.append(f'  Constraints: {d.additional_constraints}')
    lines.append(f'  Read only: {str(d.read_only).lower()}')
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    client = Client(args.node, args.wait)
    try:
        if args.verb == 'list':
            print('\n'.join(f'  {n}' for n in client.names()))
        elif args.verb == 'get':
            print(f'{args.name}: {_inline(client.values([args.name])[args.name])}')
        elif args.verb == 'describe':
            print(_describe_text(args.name, client.describe(args.name)))
        elif args.verb == 'dump':
            values = client.values(client.names())
            # the full name, as ros2 param dump writes it: the file then applies to this node
            # in its namespace, and only to it
            key = client.target if client.target.count('/') > 1 else client.target[1:]
            print(yaml.safe_dump({key: {'ros__parameters': nested(values)}}, sort_keys=True), end='')
        else:  # set
            refused = client.set(args.name, args.value)
            if refused is not None:
                raise ParamToolError(f'{client.target} refused {args.name} = {args.value}: {refused}')
            print(f'Set parameter successful: {args.name}: {_inline(client.values([args.name])[args.name])}')
        return 0
    finally:
        client.close()


def parser() -> argparse.ArgumentParser:
    """Command line of ``scripts/param``."""
    p = argparse.ArgumentParser(prog='param', description='ros2 param list/get/set/describe/dump '
                                'without ros2cli')
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument('node', help='node name, e.g. /controller')
    common.add_argument('--wait', type=float, default=5.0,
                        help='seconds to wait for the node to appear (default: 5)')
    sub = p.add_subparsers(dest='verb', required=True)
    sub.add_parser('list', parents=[common], help='names of the node\'s parameters')
    sub.add_parser('dump', parents=[common], help='all values, as a parameter file')
    for verb, what in (('get', 'one value'), ('describe', 'type, description, range')):
        sp = sub.add_parser(verb, parents=[common], help=what)
        sp.add_argument('name')
    sp = sub.add_parser('set', parents=[common], help='change a value (the node may refuse)')
    sp.add_argument('name')
    sp.add_argument('value', help='in YAML syntax: 0.8, true, [1, 2], hello')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run one verb; returns the exit code."""
    args = parser().parse_args(argv)
    if args.wait < 0:
        parser().error(f'--wait {args.wait:g}: must be >= 0 seconds')
    try:
        return run(args)
    except ParamToolError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 0


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
