"""End to end, issue 7 "Signals": SIGINT / SIGTERM to the launcher or to any one node at full
rate ends the run within the stop budget, with a complete readable bag and an exit code
saying how.

Timing: the launcher's own deadlines end every node within STOP_BUDGET_S (4.6 s, under the
issue's 5 s); the tests allow STOP_LIMIT_S = budget + a stated margin for the launcher's
tail (graph_runner.py), and check that no node needed SIGKILL, which the budget's
deadlines make independent of the machine's load.

Launcher: 130 (SIGINT) / 143 (SIGTERM). A node stopped by someone else: the launcher stops
the rest and exits 1 naming that node (the plant says 130/143 itself, every other node 0).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from graph_runner import (STOP_LIMIT_S, ensure_stopped, next_bag_file, node_pid, start_launcher,
                          wait_for_file_growth)
from ssm_common import spin
from ssm_bag.reader import open_bag

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

ONE_KHZ = ('/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
           '/ssm/camera/image_raw', '/ssm/controller/command')



def _start_full_rate(out, *extra):
    """A long lockstep run, returned once the bag is growing (the graph is at full rate)."""
    proc = start_launcher(['--scenario', 'high_speed', '--duration', '120', '--out', str(out),
                           *extra])
    try:
        wait_for_file_growth(next_bag_file(out), 2_000_000)
    except BaseException:
        proc.kill()
        proc.communicate()
        raise
    return proc


def _wait(proc, t_signal):
    try:
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        ensure_stopped(proc)
    return proc.returncode, time.monotonic() - t_signal, stdout, stderr


def _assert_complete_bag(out):
    """The bag opens, every 1 kHz stream is gap-free and within the pipeline of /clock."""
    b = open_bag(out / 'bag')  # raises a BagError if it was not closed cleanly
    counts = b.counts()
    n = counts['/clock']
    assert n > 100, counts
    report = json.loads((out / 'bag' / 'recording_report.json').read_text())
    for topic in ONE_KHZ:
        entry = report['topics'][topic]
        assert entry['missing'] == 0 and entry['out_of_order'] == 0 and entry['off_grid'] == 0, \
            (topic, entry)
        assert n - 3 <= counts[topic] <= n, (topic, counts[topic], n)
    assert counts['/ssm/vehicle/odom'] == n
    assert report['topics']['/ssm/mocap/markers']['missing'] == 0
    return counts


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_to_launcher_ends_run_within_5s_with_128_plus_signal(tmp_path, sig):
    out = tmp_path / 'run'
    proc = _start_full_rate(out)
    t0 = time.monotonic()
    proc.send_signal(sig)
    code, took, _, stderr = _wait(proc, t0)
    assert code == 128 + sig, stderr
    assert took < STOP_LIMIT_S, f'stop took {took:.2f} s'
    assert f'stopped by {signal.Signals(sig).name}' in stderr
    _assert_complete_bag(out)
    codes = json.loads((out / 'run.json').read_text())['exit_codes']
    assert all(c is not None and c >= 0 for c in codes.values()), codes  # nothing SIGKILLed
    print(f'launcher {signal.Signals(sig).name}: exit {code} after {took:.2f} s')


#: the plant's process, which hosts the recorder unless the run has --recorder-process own
HOST = 'vehicle_sim (with recorder)'


@pytest.mark.parametrize('node,sig,hosting', [
    ('vehicle_sim', signal.SIGINT, 'plant'), ('camera', signal.SIGTERM, 'plant'),
    ('controller', signal.SIGINT, 'plant'), ('mocap', signal.SIGTERM, 'plant'),
    ('recorder', signal.SIGINT, 'plant'), ('recorder', signal.SIGINT, 'own'),
    ('vehicle_sim', signal.SIGTERM, 'own'),
], ids=lambda v: v if isinstance(v, str) else signal.Signals(v).name)
def test_signal_to_one_node_ends_run_within_5s_naming_it(tmp_path, node, sig, hosting):
    """The signal goes to the process that runs ``node``: with the default hosting the
    recorder and the plant share one, which exits as the plant does (128 + n) and is named
    with both; on its own the recorder exits 0 after closing the bag."""
    out = tmp_path / 'run'
    proc = _start_full_rate(out, '--recorder-process', hosting)
    t0 = time.monotonic()
    os.kill(node_pid(out, node), sig)
    code, took, _, stderr = _wait(proc, t0)
    assert code == 1, stderr
    with_plant = node == 'vehicle_sim' or hosting == 'plant' and node == 'recorder'
    name = HOST if with_plant and hosting == 'plant' else node
    node_code = 128 + sig if with_plant else 0
    assert f'error: node {name} ended with exit code {node_code}' in stderr, stderr
    assert took < STOP_LIMIT_S, f'run took {took:.2f} s to end after the signal'
    _assert_complete_bag(out)
    codes = json.loads((out / 'run.json').read_text())['exit_codes']
    assert all(c is not None and c != -signal.SIGKILL for c in codes.values()), codes
    print(f'{node} {signal.Signals(sig).name}: launcher exit {code} after {took:.2f} s')


_HANGS_ON_CLOSE = """
import sys, time
from rclpy.node import Node
from ssm_common import spin

class HangsOnClose(Node):
    def __init__(self, context, stop):
        super().__init__('hangs_on_close', context=context)
        print('ready', flush=True)

    def close(self):  # a shutdown that never returns (stuck in the middleware, say)
        time.sleep(600)

sys.exit(spin.run(HangsOnClose, name='hangs_on_close', args=[], signal_exit=True))
"""


def test_a_node_stuck_after_a_signal_ends_itself_after_the_grace():
    """An orphaned node (launcher SIGKILLed) whose shutdown hangs must not live for ever."""
    proc = subprocess.Popen([sys.executable, '-c', _HANGS_ON_CLOSE], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout.readline().strip() == 'ready'
        t0 = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _out, err = proc.communicate(timeout=spin.STOP_GRACE_S + 30)
        took = time.monotonic() - t0
    finally:
        ensure_stopped(proc)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert f'still not stopped {spin.STOP_GRACE_S:.0f} s after SIGTERM' in err
    assert took >= spin.STOP_GRACE_S - 0.1, took  # not before the grace: a slow close may finish
