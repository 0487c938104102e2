"""Refuse to run inside another graph: one publisher per input stream, checked while running.

In ssm-sim's graph every stream has exactly one publisher. A second one on a node's input
means another graph shares this DDS domain (a second run started with ``--domain env``, a
bag played into a live graph, a stray node): its messages would be taken as this graph's,
duplicated stamps would be paired with the wrong frames, and the bag would hold both runs.
rclpy (Jazzy) gives a callback no publisher GID to filter by, so the node cannot ignore the
intruder message by message; it stops instead, with one line that names the other
publishers and the way out. Checked on a wall timer (``PERIOD_S``): a graph count costs a
few microseconds, and an intruder is caught within a second, before a lockstep run has
paired more than a handful of its messages.
"""
from __future__ import annotations

import os
from typing import Callable, Iterable

PERIOD_S = 1.0


def publishers_beyond_one(node, topics: Iterable[str]) -> dict[str, list[str]]:
    """Input topics with more than one publisher: topic -> the publishing nodes' names."""
    out = {}
    for topic in topics:
        if node.count_publishers(topic) > 1:
            infos = node.get_publishers_info_by_topic(topic)
            out[topic] = sorted(f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos)
    return out


def foreign_graph_message(extra: dict[str, list[str]]) -> str:
    """The one line a node stops with when another graph shares its domain."""
    topic, names = next(iter(extra.items()))
    domain = os.environ.get('ROS_DOMAIN_ID', '0') or '0'
    return (f'{len(names)} publishers on {topic} ({", ".join(names)}): another ssm-sim graph '
            f'shares ROS_DOMAIN_ID {domain}; stop it, or start this run with --domain auto '
            f'(the default of ./scripts/run) so that each run has a domain of its own')


def guard(node, topics: Iterable[str], fail: Callable[[str], None]) -> object:
    """Check ``topics`` every ``PERIOD_S`` and call ``fail(message)`` once on an intruder.

    ``fail`` is the node's failure path (``StopFlag.fail``); returns the timer.
    """
    topics = list(topics)
    fired = []

    def check() -> None:
        if fired:
            return
        extra = publishers_beyond_one(node, topics)
        if extra:
            fired.append(True)
            fail(foreign_graph_message(extra))
    return node.create_timer(PERIOD_S, check)
