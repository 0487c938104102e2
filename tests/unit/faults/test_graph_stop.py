"""``ssm_bringup.processes.Graph.stop``: every node ends within the 4.6 s budget whatever it does
with SIGINT / SIGTERM, in order (plant first), with exit codes that say how each ended.

Each stand-in node prints ``ready`` once its signal handlers are installed; the tests wait
for that line in every log instead of sleeping. Time bounds come from the budget's own
deadlines (SIGTERM at TERM_AT, SIGKILL at KILL_AT of STOP_BUDGET_S) plus a stated margin.
"""
from __future__ import annotations

import signal
import sys
import time

from ssm_bringup.graph import NodeSpec
from ssm_bringup.processes import KILL_AT, STOP_BUDGET_S, TERM_AT, Graph, NodeProcess, clean_shared_memory

READY = "; print('ready', flush=True)"
POLITE = 'import signal,sys,time; signal.signal(signal.SIGINT, lambda *a: sys.exit(0))' + READY + '; time.sleep(60)'
DEAF_TO_SIGINT = 'import signal,time; signal.signal(signal.SIGINT, signal.SIG_IGN)' + READY + '; time.sleep(60)'
STUCK = ('import signal,time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
         'signal.signal(signal.SIGTERM, signal.SIG_IGN)' + READY + '; time.sleep(60)')
SLOW_DRAIN = ('import signal,sys,time\nstop = []\nsignal.signal(signal.SIGINT, lambda *a: stop.append(1))\n'
              "print('ready', flush=True)\n"
              'while not stop: time.sleep(0.01)\ntime.sleep(1.5)\nsys.exit(0)')
#: a wait returns, and a signal is delivered, a scheduler slice or so late on a loaded
#: 2-core machine; 0.5 s is ~50 such slices
MARGIN_S = 0.5


def _wait_ready(g: Graph, timeout: float = 60.0) -> None:
    """Block until every node has printed ``ready`` (its handlers are installed)."""
    deadline = time.monotonic() + timeout
    waiting = list(g.nodes)
    while waiting:
        waiting = [n for n in waiting if b'ready' not in n.log_path.read_bytes()]
        assert time.monotonic() < deadline, f'not ready after {timeout} s: {[n.name for n in waiting]}'
        time.sleep(0.01)


def _clean_up_time() -> float:
    """Wall time of the shared-memory clean-up that ``Graph.stop`` runs after the budget [s]."""
    t0 = time.monotonic()
    clean_shared_memory()
    return time.monotonic() - t0


def _node(tmp_path, name: str, code: str) -> NodeProcess:
    spec = NodeSpec(name, 'pkg', name, (), '')
    return NodeProcess(spec, [sys.executable, '-c', code], tmp_path / f'{name}.log')


def test_stop_ends_stuck_nodes_within_the_budget_with_telling_exit_codes(tmp_path):
    nodes = [_node(tmp_path, 'recorder', SLOW_DRAIN), _node(tmp_path, 'camera', STUCK),
             _node(tmp_path, 'controller', DEAF_TO_SIGINT), _node(tmp_path, 'vehicle_sim', POLITE)]
    g = Graph(nodes)
    g.start({})
    _wait_ready(g)
    t0 = time.monotonic()
    codes = g.stop()
    took = time.monotonic() - t0
    # the stuck one is SIGKILLed at KILL_AT of the budget, not before (exact: monotonic deadlines)
    assert took >= KILL_AT * STOP_BUDGET_S, took
    # and the stop ends at the budget, plus the clean-up it runs after, plus the margin
    assert took < STOP_BUDGET_S + _clean_up_time() + MARGIN_S, took
    assert codes == {'vehicle_sim': 0, 'recorder': 0, 'controller': -signal.SIGTERM,
                     'camera': -signal.SIGKILL}, codes
    print(f'stop took {took:.2f} s: {codes}')


def test_polite_graph_stops_at_once(tmp_path):
    g = Graph([_node(tmp_path, n, POLITE) for n in ('vehicle_sim', 'camera', 'recorder')])
    g.start({})
    _wait_ready(g)
    t0 = time.monotonic()
    codes = g.stop()
    took = time.monotonic() - t0
    assert set(codes.values()) == {0}, codes   # each ended on SIGINT: none needed SIGTERM
    # nobody waited for a deadline: well before SIGTERM's
    assert took < TERM_AT * STOP_BUDGET_S + _clean_up_time() + MARGIN_S, took
