"""End to end: ./scripts/run's launcher starts the whole graph, records and analyses."""
from __future__ import annotations

import json
import os
import signal
import time

import numpy as np
import pytest

import oval
from graph_runner import (ensure_stopped, next_bag_file, node_pid, run_launcher, start_launcher, stop,
                          wait_for_file_growth)
from ssm_bag import odometry
from ssm_bag.reader import open_bag

pytestmark = pytest.mark.e2e

ONE_KHZ = ('/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
           '/ssm/camera/image_raw', '/ssm/controller/command')


@pytest.mark.slow
def test_short_lockstep_run_is_complete_with_exact_counts(tmp_path):
    out = tmp_path / 'run'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '2.0', '--seed', '4', '--out', str(out)])
    assert res.returncode == 0, res.stderr[-3000:]
    for path in ('bag/metadata.yaml', 'metrics.json', 'run.json', 'launch_overrides.yaml',
                 'logs/vehicle_sim.log'):
        assert (out / path).is_file(), path
    assert list((out / 'figures').glob('*.png')), 'no figures written'
    counts = open_bag(out / 'bag').counts()
    for topic in ONE_KHZ:
        assert counts[topic] == 2000, (topic, counts[topic])
    assert counts['/ssm/mocap/markers'] in (480, 481)  # floor(1999 * 0.24) + 1 = 480
    assert counts['/ssm/controller/log'] == 200
    assert counts['/ssm/camera/camera_info'] == 1
    # the metrics of the real run against the bag, recomputed here with the hand-written
    # oval (tests/support/oval.py) rather than the analysis' Course
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['sim_duration_s'] == pytest.approx(1.999, abs=1e-9)   # last of 2000 1 ms steps
    assert metrics['lap_length_m'] == pytest.approx(oval.LAP, abs=1e-12)
    for topic in ONE_KHZ:
        assert metrics['counts'][topic]['received'] == counts[topic] == 2000
        assert metrics['counts'][topic]['missing_total'] == 0
    od = odometry(open_bag(out / 'bag'))
    front, rear = oval.axles(od.x, od.y, od.theta)
    d_front = oval.distance(front[:, 0], front[:, 1])
    o = metrics['overall']
    assert o['laps_completed'] == 0 and metrics['laps'][0]['complete'] is False  # ~2 m of 4.54
    assert o['front_rms'] == pytest.approx(float(np.sqrt(np.mean(d_front ** 2))), abs=1e-9)
    assert o['front_max'] == pytest.approx(float(np.max(np.abs(d_front))), abs=1e-9)
    path = float(np.sum(np.hypot(*np.diff(front, axis=0).T)))
    assert o['front_speed_mean'] == pytest.approx(path / 1.999, rel=0.01)
    assert 0.8 < o['front_speed_mean'] < 1.0   # duty 0.45: top 0.99 m/s, starts at 1.0 m/s
    # the paper sees no drift below ~1.3 m/s
    assert o['drift_count'] == 0 and metrics['drift_episodes'] == []


@pytest.mark.parametrize('args,needle', [
    (['--scenario', 'no_such_scenario'], 'unknown scenario'),
    (['--param', 'controller.kp'], 'expected NODE.NAME=VALUE'),
    (['--param', 'nosuchnode.kp=1'], 'unknown node'),
    (['--param', 'vehicle_sim.sim.physics_step=-1'], 'allowed range'),
    (['--param', 'vehicle_sim.sim.physics_step=.nan'], 'not a finite number'),
    (['--param', 'controller.no_such_parameter=1'], 'unknown parameter'),
])
def test_bad_input_exits_2_with_one_line_and_starts_nothing(tmp_path, args, needle):
    out = tmp_path / 'bad'
    res = run_launcher(args + ['--out', str(out), '--duration', '1'], timeout=60)
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and needle in lines[0], res.stderr
    assert not (out / 'bag').exists() and not (out / 'logs').exists()


@pytest.mark.slow
def test_killing_one_node_stops_the_rest_and_names_it(tmp_path):
    out = tmp_path / 'kill'
    proc = start_launcher(['--scenario', 'low_speed', '--duration', '120', '--out', str(out)])
    try:
        wait_for_file_growth(next_bag_file(out), 2_000_000)
        pid = node_pid(out, 'camera')
        os.kill(pid, signal.SIGKILL)
        _stdout, stderr = proc.communicate(timeout=60)
    finally:
        ensure_stopped(proc)
    assert proc.returncode == 1, stderr
    assert 'node camera ended' in stderr
    assert open_bag(out / 'bag').counts()['/ssm/vehicle/odom'] > 0  # the bag was closed cleanly


@pytest.mark.slow
def test_sigint_closes_a_complete_bag(tmp_path):
    out = tmp_path / 'sigint'
    proc = start_launcher(['--scenario', 'high_speed', '--duration', '120', '--out', str(out)])
    try:
        wait_for_file_growth(next_bag_file(out), 3_000_000)
        code, _, stderr = stop(proc, signal.SIGINT)
    finally:
        ensure_stopped(proc)
    assert code == 130, stderr
    bag = open_bag(out / 'bag')
    counts = bag.counts()
    n = counts['/ssm/vehicle/odom']
    assert n > 100
    # lockstep: every state got its frame and its command before the stop (within the pipeline)
    assert abs(counts['/ssm/camera/image_raw'] - n) <= 2
    assert abs(counts['/ssm/controller/command'] - n) <= 2



def _node_processes(out) -> list[int]:
    marker = str(out / 'launch_overrides.yaml').encode()
    pids = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/cmdline', 'rb') as fh:
                    if marker in fh.read():
                        pids.append(int(entry))
            except OSError:
                pass
    return pids


@pytest.mark.slow
def test_a_killed_launcher_leaves_no_node_behind(tmp_path):
    out = tmp_path / 'orphans'
    proc = start_launcher(['--scenario', 'low_speed', '--duration', '120', '--out', str(out)])
    try:
        wait_for_file_growth(next_bag_file(out), 500_000)
        # plant (with the recorder), camera, controller, mocap
        assert len(_node_processes(out)) == 4
        proc.kill()  # SIGKILL: the launcher cannot stop anything itself
        proc.communicate(timeout=30)
        deadline = time.monotonic() + 15
        while _node_processes(out) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _node_processes(out) == []
    finally:
        for pid in _node_processes(out):
            os.kill(pid, signal.SIGKILL)
