"""``ssm_bringup.processes.Graph.stop``: every node ends within the 5 s budget whatever it does
with SIGINT / SIGTERM, in order (plant first), with exit codes that say how each ended."""
from __future__ import annotations

import signal
import sys
import time

from ssm_bringup.processes import STOP_BUDGET_S, Graph, NodeProcess
from ssm_bringup.graph import NodeSpec

POLITE = 'import signal,sys,time; signal.signal(signal.SIGINT, lambda *a: sys.exit(0)); time.sleep(60)'
DEAF_TO_SIGINT = 'import signal,time; signal.signal(signal.SIGINT, signal.SIG_IGN); time.sleep(60)'
STUCK = ('import signal,time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
         'signal.signal(signal.SIGTERM, signal.SIG_IGN); time.sleep(60)')
SLOW_DRAIN = ('import signal,sys,time\nstop = []\nsignal.signal(signal.SIGINT, lambda *a: stop.append(1))\n'
              'while not stop: time.sleep(0.01)\ntime.sleep(1.5)\nsys.exit(0)')


def _node(tmp_path, name: str, code: str) -> NodeProcess:
    spec = NodeSpec(name, 'pkg', name, (), '')
    return NodeProcess(spec, [sys.executable, '-c', code], tmp_path / f'{name}.log')


def test_stop_ends_stuck_nodes_within_the_budget_with_telling_exit_codes(tmp_path):
    nodes = [_node(tmp_path, 'recorder', SLOW_DRAIN), _node(tmp_path, 'camera', STUCK),
             _node(tmp_path, 'controller', DEAF_TO_SIGINT), _node(tmp_path, 'vehicle_sim', POLITE)]
    g = Graph(nodes)
    g.start({})
    time.sleep(0.5)  # let the interpreters install their handlers
    t0 = time.monotonic()
    codes = g.stop()
    took = time.monotonic() - t0
    assert took < 5.0, took
    assert took >= 0.9 * STOP_BUDGET_S - 0.2  # the stuck one was given its chance first
    assert codes == {'vehicle_sim': 0, 'recorder': 0, 'controller': -signal.SIGTERM,
                     'camera': -signal.SIGKILL}, codes
    print(f'stop took {took:.2f} s: {codes}')


def test_polite_graph_stops_at_once(tmp_path):
    g = Graph([_node(tmp_path, n, POLITE) for n in ('vehicle_sim', 'camera', 'recorder')])
    g.start({})
    time.sleep(0.5)
    t0 = time.monotonic()
    codes = g.stop()
    assert time.monotonic() - t0 < 1.5 and set(codes.values()) == {0}, codes
