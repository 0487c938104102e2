"""``scripts/topic``: ``ros2 topic list | echo | hz | info`` for machines without ros2cli.

Behaves like its ros2cli namesakes (Jazzy) with a direct node (no daemon):

* ``list [-t] [-c] [--include-hidden-topics]``: topic names, sorted, once discovery has
  found another node (at most ``--wait`` s) plus ``--spin-time`` s for the rest.
* ``echo TOPIC [TYPE] [--once] [--count N] [--no-arr] [--no-str] [--full-length]
  [-l N]``: messages as YAML, each followed by ``---``. The type comes from the graph
  (``get_topic_names_and_types``); the QoS starts from ``sensor_data`` and takes
  reliability and durability from the publishers' endpoint QoS when all of them agree
  (as ``ros2 topic echo`` does), so transient-local topics deliver their history. Arrays,
  strings and bytes longer than ``--truncate-length`` (128) are cut with ``'...'``;
  ``--no-arr`` prints ``<sequence type: T, length: N>`` / ``<array type: T[N]>`` instead.
* ``hz TOPIC [--window N] [--sim-time]``: once a second, the rate over the last N arrival
  intervals (wall clock; with ``--sim-time`` over the header stamps, i.e. per sim second),
  on serialized messages: no deserialisation cost at 1 kHz.
* ``info TOPIC [--verbose]``: type, publisher and subscription counts (and endpoints).

The caller's ``ROS_DOMAIN_ID`` and discovery settings apply. A topic that does not appear
within ``--wait`` s is an error listing the topics seen (exit 1). SIGINT / SIGTERM end
``echo`` and ``hz`` with exit 0; a bad command line exits 2.
"""
from __future__ import annotations

import argparse
import array
import importlib
import os
import signal
import sys
import time
from typing import Any, Callable, Sequence

import numpy as np
import rclpy
import yaml
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.expand_topic_name import expand_topic_name
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rosidl_parser import definition as idl

from ssm_common import raw_cdr

DEFAULT_TRUNCATE_LENGTH = 128
DEFAULT_WINDOW = 10000


class ToolError(Exception):
    """A failure the user can act on; printed as one line, exit code 1."""


# --- message -> YAML (the layout of rosidl_runtime_py.message_to_yaml) -------------------

def _type_name(t: Any) -> str:
    if isinstance(t, idl.BasicType):
        return t.typename
    if isinstance(t, idl.AbstractWString):
        return 'wstring'
    if isinstance(t, idl.AbstractString):
        return 'string'
    if isinstance(t, idl.NamespacedType):
        return '/'.join(t.namespaced_name())
    return 'unknown'


def _abbreviate(value: Sequence[Any], field_type: Any) -> str:
    name = _type_name(field_type.value_type)
    if isinstance(field_type, idl.Array):
        return f'<array type: {name}[{field_type.size}]>'
    if isinstance(field_type, idl.BoundedSequence):
        return f'<sequence type: {name}[{field_type.maximum_size}], length: {len(value)}>'
    return f'<sequence type: {name}, length: {len(value)}>'


def to_plain(value: Any, field_type: Any = None, *, truncate: int | None = DEFAULT_TRUNCATE_LENGTH,
             no_arr: bool = False, no_str: bool = False) -> Any:
    """A message (or field value) as dicts, lists and scalars, in field order."""
    if isinstance(value, bytes):
        cut = truncate is not None and len(value) > truncate
        return ''.join(chr(c) for c in (value[:truncate] if cut else value)) + ('...' if cut else '')
    if isinstance(value, str):
        if no_str:
            return f'<string length: <{len(value)}>>'
        return value[:truncate] + '...' if truncate is not None and len(value) > truncate else value
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        if no_arr and field_type is not None:
            return _abbreviate(value, field_type)
        items = value.tolist() if isinstance(value, (array.array, np.ndarray)) else list(value)
        cut = truncate is not None and len(items) > truncate
        out = [to_plain(v, truncate=truncate, no_arr=no_arr, no_str=no_str)
               for v in (items[:truncate] if cut else items)]
        return out + ['...'] if cut else out
    if isinstance(value, np.number):
        return value.item()
    if isinstance(value, (bool, int, float)):
        return value
    return {name: to_plain(getattr(value, name), t, truncate=truncate, no_arr=no_arr, no_str=no_str)
            for name, t in zip(value.get_fields_and_field_types(), value.SLOT_TYPES)}


def message_to_yaml(msg: Any, **options: Any) -> str:
    """YAML block text of a message, as ``ros2 topic echo`` prints it (before ``---``)."""
    return yaml.dump(to_plain(msg, **options), allow_unicode=True, width=sys.maxsize,
                     default_flow_style=False, sort_keys=False)


# --- graph ---------------------------------------------------------------------------

def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Name`` (or ``pkg/Name``)."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ToolError(f'{type_name!r} is not a message type; expected pkg/msg/Name')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])
    except (ImportError, AttributeError) as exc:
        raise ToolError(f'cannot load message type {type_name}: {exc}; is its package built '
                        f'and sourced (scripts/lib/bootstrap.sh)?') from exc


class Graph:
    """A hidden node of the tool with its own context, executor and stop flag."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(f'_ssm_topic_tool_{os.getpid()}', context=self.context,
                         start_parameter_services=False, enable_rosout=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.stopped = False

    def spin_for(self, seconds: float, until: Callable[[], bool] = lambda: False) -> None:
        """Process callbacks for ``seconds`` (forever if negative) or until ``until()``/stop."""
        end = None if seconds < 0 else time.monotonic() + seconds
        while not self.stopped and not until() and (end is None or time.monotonic() < end):
            self.executor.spin_once(timeout_sec=0.05 if end is None
                                    else max(0.0, min(0.05, end - time.monotonic())))

    def others_seen(self) -> bool:
        """Whether a node other than the tool's own has been discovered."""
        me = (self.node.get_name(), self.node.get_namespace())
        return any(n != me for n in self.node.get_node_names_and_namespaces())

    def topics(self, hidden: bool = True) -> list[tuple[str, list[str]]]:
        """Sorted ``(name, types)`` of the graph."""
        return sorted((n, t) for n, t in self.node.get_topic_names_and_types()
                      if hidden or not topic_or_service_is_hidden(n))

    def resolve(self, topic: str, wait: float) -> tuple[str, str]:
        """Expanded name and type of ``topic``, waiting up to ``wait`` s for it to appear."""
        try:
            name = expand_topic_name(topic, self.node.get_name(), self.node.get_namespace())
        except ValueError as exc:
            raise ToolError(f'invalid topic name {topic!r}: {exc}') from exc
        found: dict[str, list[str]] = {}

        def seen() -> bool:
            found.update(self.topics())
            return name in found
        self.spin_for(wait, seen)
        if name not in found:
            if self.stopped:
                raise KeyboardInterrupt
            listing = ', '.join(sorted(n for n in found if not topic_or_service_is_hidden(n))) or 'none'
            raise ToolError(f"unknown topic '{name}' (waited {wait:g} s); topics seen: {listing}")
        if len(found[name]) > 1:
            raise ToolError(f"topic '{name}' has more than one type: {', '.join(found[name])}")
        return name, found[name][0]

    def qos_for(self, topic: str, reliability: str | None = None,
                durability: str | None = None) -> QoSProfile:
        """``sensor_data`` with reliability / durability of the publishers (ros2 topic echo),
        or as given (``--qos-reliability``, ``--qos-durability``)."""
        profile = QoSProfile(**{k: getattr(qos_profile_sensor_data, k) for k in
                                ('history', 'depth', 'reliability', 'durability')})
        pubs = self.node.get_publishers_info_by_topic(topic)
        if pubs and (reliability is None or durability is None):
            reliable = sum(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in pubs)
            latched = sum(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
            profile.reliability = (ReliabilityPolicy.RELIABLE if reliable == len(pubs)
                                   else ReliabilityPolicy.BEST_EFFORT)
            profile.durability = (DurabilityPolicy.TRANSIENT_LOCAL if latched == len(pubs)
                                  else DurabilityPolicy.VOLATILE)
            if 0 < reliable < len(pubs) or 0 < latched < len(pubs):
                print('Some, but not all, publishers offer RELIABLE / TRANSIENT_LOCAL; '
                      'subscribing with BEST_EFFORT / VOLATILE to reach all of them',
                      file=sys.stderr, flush=True)
        if reliability is not None:
            profile.reliability = ReliabilityPolicy.RELIABLE if reliability == 'reliable' \
                else ReliabilityPolicy.BEST_EFFORT
        if durability is not None:
            profile.durability = DurabilityPolicy.TRANSIENT_LOCAL if durability == 'transient_local' \
                else DurabilityPolicy.VOLATILE
        return profile

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


# --- verbs ---------------------------------------------------------------------------

def cmd_list(g: Graph, args: argparse.Namespace) -> None:
    # Without a daemon the graph arrives by discovery (0.2-3 s here): wait for the first
    # other node (at most --wait s), then --spin-time s more for the rest of the graph.
    g.spin_for(args.wait, g.others_seen)
    g.spin_for(args.spin_time)
    topics = g.topics(hidden=args.include_hidden_topics)
    if args.count_topics:
        print(len(topics))
        return
    for name, types in topics:
        print(f'{name} [{", ".join(types)}]' if args.show_types else name)


def cmd_echo(g: Graph, args: argparse.Namespace) -> None:
    if args.message_type:
        name = expand_topic_name(args.topic, g.node.get_name(), g.node.get_namespace())
        type_name = args.message_type
        g.spin_for(args.spin_time, lambda: bool(g.node.get_publishers_info_by_topic(name)))
    else:
        name, type_name = g.resolve(args.topic, args.wait)
        # the topic exists as soon as any endpoint is known; its QoS comes from the
        # publishers, so give them the same time to be discovered (a latched topic seen
        # first through its subscribers would otherwise be read volatile and never arrive)
        g.spin_for(args.wait, lambda: bool(g.node.get_publishers_info_by_topic(name)))
    limit = 1 if args.once else args.count
    received = 0
    options = dict(truncate=None if args.full_length else args.truncate_length,
                   no_arr=args.no_arr, no_str=args.no_str)

    def on_message(msg: Any) -> None:
        nonlocal received
        if limit and received >= limit:
            return
        received += 1
        print(message_to_yaml(msg, **options) + '---', flush=True)

    g.node.create_subscription(message_class(type_name), name, on_message,
                               g.qos_for(name, args.qos_reliability, args.qos_durability))
    g.spin_for(-1, lambda: bool(limit) and received >= limit)


def stamped(type_name: str) -> bool:
    """Whether messages of ``type_name`` begin with a time stamp (a Header, or a Clock)."""
    if type_name == 'rosgraph_msgs/msg/Clock':
        return True
    fields = message_class(type_name).get_fields_and_field_types()
    return next(iter(fields.items()), (None, None)) == ('header', 'std_msgs/Header')


def cmd_hz(g: Graph, args: argparse.Namespace) -> None:
    name, type_name = g.resolve(args.topic, args.wait)
    if args.sim_time and not stamped(type_name):
        raise ToolError(f'{name} ({type_name}) has no header stamp; --sim-time needs one')
    arrivals: list[int] = []
    last_report = [0]
    clock = raw_cdr.clock_ns if args.sim_time else (lambda _data: time.monotonic_ns())

    def on_message(data: bytes) -> None:
        try:
            arrivals.append(clock(data))
        except raw_cdr.CdrDecodeError:
            return
        if len(arrivals) > args.window + 1:
            del arrivals[:len(arrivals) - args.window - 1]

    def report() -> None:
        if len(arrivals) < 2 or arrivals[-1] == last_report[0]:
            return
        last_report[0] = arrivals[-1]
        d = np.diff(np.array(arrivals, dtype=np.int64)) / 1e9
        if not d.mean() > 0:
            return  # stamps not advancing (paused, or a publisher without sim time)
        print(f'average rate{" (sim time)" if args.sim_time else ""}: {1.0 / d.mean():.3f}\n\tmin: {d.min():.3f}s max: {d.max():.3f}s '
              f'std dev: {d.std():.5f}s window: {len(d) + 1}', flush=True)

    g.node.create_subscription(message_class(type_name), name, on_message,
                               qos_profile_sensor_data, raw=True)
    g.node.create_timer(1.0, report)
    g.spin_for(-1)


def cmd_info(g: Graph, args: argparse.Namespace) -> None:
    name, _ = g.resolve(args.topic, args.wait)
    g.spin_for(args.spin_time)  # let the remaining endpoints of the topic arrive
    types = dict(g.topics())[name]
    end = '\n\n' if args.verbose else '\n'
    print(f'Type: {types[0] if len(types) == 1 else types}', end=end)
    print(f'Publisher count: {g.node.count_publishers(name)}', end=end)
    if args.verbose:
        for info in g.node.get_publishers_info_by_topic(name):
            print(info, end=end)
    print(f'Subscription count: {g.node.count_subscribers(name)}', end=end)
    if args.verbose:
        for info in g.node.get_subscriptions_info_by_topic(name):
            print(info, end=end)


def _nonnegative(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError('must be a non-negative integer')
    return value


#: default --spin-time [s]: ros2cli's 0.5 s missed two of a running graph's three
#: subscribers of /ssm/vehicle/odom on this 2-core machine under load
SPIN_TIME_S = 2.0


def parser() -> argparse.ArgumentParser:
    """Command line of ``scripts/topic``."""
    p = argparse.ArgumentParser(prog='topic', description='ros2 topic list/echo/hz/info without ros2cli')
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument('--spin-time', type=float, default=SPIN_TIME_S,
                        help='seconds of discovery after the first other node / the topic '
                        f'appeared, before listing / counting (default: {SPIN_TIME_S:g}; there is '
                        'no ros2 daemon holding the graph)')
    common.add_argument('--wait', type=float, default=5.0,
                        help='seconds to wait for TOPIC (list: any other node) to appear '
                        '(default: 5)')
    sub = p.add_subparsers(dest='verb', required=True)
    s = sub.add_parser('list', parents=[common], help='list the topics of the graph')
    s.add_argument('-t', '--show-types', action='store_true', help='also print the types')
    s.add_argument('-c', '--count-topics', action='store_true', help='print the number of topics')
    s.add_argument('--include-hidden-topics', action='store_true')
    s.set_defaults(run=cmd_list)
    s = sub.add_parser('echo', parents=[common], help='print messages as YAML')
    s.add_argument('topic')
    s.add_argument('message_type', nargs='?', help='pkg/msg/Name (default: from the graph)')
    s.add_argument('--once', action='store_true', help='print one message, then exit')
    s.add_argument('--count', type=_nonnegative, default=0, help='exit after N messages')
    s.add_argument('--no-arr', action='store_true', help="don't print array fields")
    s.add_argument('--no-str', action='store_true', help="don't print string fields")
    s.add_argument('-f', '--full-length', action='store_true', help='never truncate')
    s.add_argument('-l', '--truncate-length', type=_nonnegative, default=DEFAULT_TRUNCATE_LENGTH,
                   help=f'cut arrays, bytes and strings after N (default: {DEFAULT_TRUNCATE_LENGTH})')
    s.add_argument('--qos-durability', choices=('volatile', 'transient_local'),
                   help='volatile: only messages published from now on, not the history a '
                   'transient-local publisher keeps (default: as the publishers offer)')
    s.add_argument('--qos-reliability', choices=('reliable', 'best_effort'),
                   help='(default: as the publishers offer)')
    s.set_defaults(run=cmd_echo)
    s = sub.add_parser('hz', parents=[common], help='print the average receive rate')
    s.add_argument('topic')
    s.add_argument('-w', '--window', type=int, default=DEFAULT_WINDOW,
                   help=f'intervals in the average (default: {DEFAULT_WINDOW})')
    s.add_argument('--sim-time', action='store_true',
                   help='rate per second of the messages\' header stamps (sim time) instead of '
                   'per wall second of their arrival: a lockstep run at RTF 0.6 shows 1000, '
                   'not 600, for the 1 kHz topics')
    s.set_defaults(run=cmd_hz)
    s = sub.add_parser('info', parents=[common], help='type and endpoint counts of a topic')
    s.add_argument('topic')
    s.add_argument('-v', '--verbose', action='store_true', help='print every endpoint and its QoS')
    s.set_defaults(run=cmd_info)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run one verb; returns the exit code (0 done or stopped by a signal, 1 error)."""
    args = parser().parse_args(argv)
    if getattr(args, 'window', 1) < 1:
        parser().error('--window must be at least 1')
    graph = Graph()

    def on_signal(_signum: int, _frame: Any) -> None:
        graph.stopped = True
    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        args.run(graph, args)
        return 0
    except ToolError as exc:
        print(f'topic {args.verb}: {exc}', file=sys.stderr, flush=True)
        return 1
    except KeyboardInterrupt:
        return 0
    except BrokenPipeError:  # e.g. `topic echo X | head`: the reader is gone, nothing to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        graph.close()


if __name__ == '__main__':
    from ssm_common.cli_exit import run_main
    sys.exit(run_main(main))
