"""``scripts/view``: serve a running graph's topics to Foxglove (the ``view`` node, standalone).

    scripts/view                       # ws://127.0.0.1:8765, the graph on $ROS_DOMAIN_ID
    scripts/view --domain 3 --port 9000 --image-rate 10
    scripts/view --all-topics          # also /clock, joint_states and the command

Connect Foxglove to the printed address ("Open connection" > Foxglove WebSocket) and load
foxglove/ssm.json. Ctrl-C stops it; the graph does not notice (the view is not a follower).
Exit codes: 0 stopped, 1 the server could not start (port in use), 2 bad parameters.
"""
from __future__ import annotations

import argparse
import os
import sys

from ssm_view.core.params import VIEWABLE_TOPICS, ViewParams


def ros_args(args: argparse.Namespace) -> list[str]:
    """The node's command line for the options given."""
    out = ['view', '--ros-args']
    for name in ('host', 'port', 'image_rate', 'scalar_rate'):
        value = getattr(args, name)
        if value is not None:
            out += ['-p', f'{name}:={value}']
    topics = VIEWABLE_TOPICS if args.all_topics else args.topics
    if topics:
        out += ['-p', 'topics:=[' + ','.join(f"'{t}'" for t in topics) + ']']
    return out


def parser() -> argparse.ArgumentParser:
    """The command line of ``scripts/view``."""
    defaults = ViewParams()
    ap = argparse.ArgumentParser(prog='scripts/view', description=__doc__.split('\n')[0])
    ap.add_argument('--host', help=f'bind address (default {defaults.host}; another address '
                                   f'lets anyone who reaches it watch, unauthenticated)')
    ap.add_argument('--port', type=int, help=f'TCP port (default {defaults.port})')
    ap.add_argument('--image-rate', dest='image_rate', type=float,
                    help=f'frames forwarded per wall second (default {defaults.image_rate:g})')
    ap.add_argument('--scalar-rate', dest='scalar_rate', type=float,
                    help=f'messages of each fast stream per wall second (default '
                         f'{defaults.scalar_rate:g})')
    which = ap.add_mutually_exclusive_group()
    which.add_argument('--topics', nargs='+', metavar='TOPIC',
                       help='topics to serve (default: the layout\'s, ' +
                            ' '.join(defaults.topics) + ')')
    which.add_argument('--all-topics', action='store_true',
                       help='serve every topic it can (' + ' '.join(VIEWABLE_TOPICS) + '); each '
                            'extra 1 kHz stream costs the graph a delivery per message')
    ap.add_argument('--domain', type=int, help='ROS_DOMAIN_ID of the graph (default: the '
                                               'environment\'s; ./scripts/run prints its own)')
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    from ssm_common import spin
    from ssm_view.node import ViewNode
    return spin.run(ViewNode, name='view', args=ros_args(args), executor='events')


if __name__ == '__main__':
    sys.exit(main())
