"""End to end: the launcher's modes and the command-line tools around a run (issue 18, item 6).

Each run is short (1 sim s, low speed unless said); one default-location run is recorded
once for the module and read by several tests. Exercised: the default ``runs/<timestamp>/``
and ``runs/latest``, ``--list-scenarios``, ``--no-record``, ``--realtime`` (frames counted,
lateness reported), ``static_friction``, ``inputs.sync: latest``, ``scripts/bag info`` on a
good bag, ``scripts/param`` against the real nodes, and the headless command line.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import oval
from graph_runner import (LAUNCHER, STOP_LIMIT_S, ensure_stopped, next_bag_file, run_launcher,
                          start_launcher, stop, wait_for_file_growth)
from ssm_bag import named_scalars, odometry, open_bag

pytestmark = pytest.mark.e2e

SCENARIOS = ('high_speed', 'low_speed', 'static_friction')
ROOT = Path(__file__).resolve().parents[2]


def _tool(module: str, *args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', module, *args], capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ), stdin=subprocess.DEVNULL)


@pytest.fixture(scope='module')
def default_run(tmp_path_factory):
    """A run without --out, from a fresh working directory: it lands in runs/<timestamp>/."""
    cwd = tmp_path_factory.mktemp('cwd')
    res = subprocess.run(LAUNCHER + ['--quiet', '--scenario', 'low_speed', '--duration', '1.0',
                                     '--seed', '3'], capture_output=True, text=True, timeout=300,
                         env=dict(os.environ), stdin=subprocess.DEVNULL, cwd=cwd)
    assert res.returncode == 0, res.stderr[-3000:]
    return cwd, res


@pytest.mark.slow
def test_default_output_is_runs_timestamp_and_latest_points_at_it(default_run):
    cwd, res = default_run
    runs = [p for p in (cwd / 'runs').iterdir() if p.name != 'latest']
    assert len(runs) == 1 and re.fullmatch(r'\d{8}-\d{6}', runs[0].name), runs
    latest = cwd / 'runs' / 'latest'
    assert latest.is_symlink() and latest.resolve() == runs[0].resolve()
    assert (latest / 'bag' / 'metadata.yaml').is_file() and (latest / 'metrics.json').is_file()
    assert f'bag:     {runs[0].resolve() / "bag"}' in res.stdout, res.stdout


@pytest.mark.slow
def test_bag_info_on_a_good_bag_lists_every_topic_with_its_count(default_run):
    cwd, _ = default_run
    bag = cwd / 'runs' / 'latest' / 'bag'
    res = _tool('ssm_bag.cli', 'info', str(bag))
    assert res.returncode == 0 and res.stderr == '', res.stderr
    counts = open_bag(bag).counts()
    for topic, n in counts.items():
        assert re.search(rf'^  {re.escape(topic)}\s+{n}\s+\S+/msg/\S+$', res.stdout, re.M), (topic, res.stdout)
    assert f'messages:  {sum(counts.values())}' in res.stdout
    assert 'sim time:  0.000 s .. 0.999 s' in res.stdout            # 1000 steps of 1 ms
    assert 'all topics on their grid: True' in res.stdout


def test_list_scenarios_prints_every_bundled_scenario_and_starts_nothing(tmp_path):
    res = subprocess.run(LAUNCHER + ['--list-scenarios'], capture_output=True, text=True, timeout=60,
                         env=dict(os.environ), stdin=subprocess.DEVNULL, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    names = [line.split()[0] for line in res.stdout.splitlines() if line.strip()]
    bundled = sorted(p.stem for p in (ROOT / 'ros2_ws/src/ssm_bringup/config/scenarios').glob('*.yaml'))
    assert names == bundled and set(SCENARIOS) <= set(names), res.stdout
    assert all(len(line.split(None, 1)) == 2 for line in res.stdout.splitlines())  # a description each
    assert not (tmp_path / 'runs').exists()


@pytest.mark.slow
def test_no_record_runs_the_graph_without_a_bag(tmp_path):
    out = tmp_path / 'norec'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '1.0', '--no-record', '--out', str(out)])
    assert res.returncode == 0, res.stderr[-3000:]
    assert not (out / 'bag').exists() and not (out / 'metrics.json').exists()
    assert not (out / 'logs' / 'recorder.log').exists()           # the recorder is not started
    run = json.loads((out / 'run.json').read_text())
    assert set(run['exit_codes']) == {'vehicle_sim', 'camera', 'controller', 'mocap'}, run
    assert run['plant']['steps'] == 1000 and run['plant']['mode'] == 'lockstep'
    assert 'bag:' not in res.stdout


@pytest.mark.slow
def test_realtime_run_counts_its_frames_and_reports_lateness(tmp_path):
    out = tmp_path / 'rt'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '1.0', '--realtime', '--out', str(out)])
    assert res.returncode == 0, res.stderr[-3000:]
    stats = json.loads((out / 'run.json').read_text())['plant']
    assert stats['mode'] == 'realtime' and stats['steps'] == 1000, stats
    assert 0 <= stats['late_steps'] <= stats['steps'] and 0 <= stats['steps_over_2ms'] <= stats['steps']
    assert stats['worst_lag_ms'] >= 0.0
    # every frame of the run is accounted for: received by the bag, or counted missing
    frames = json.loads((out / 'metrics.json').read_text())['frames']['camera']
    assert frames['expected'] == 1000, frames
    assert frames['received'] + frames['missing_total'] == frames['expected'], frames
    assert frames['received'] == open_bag(out / 'bag').counts()['/ssm/camera/image_raw']
    # lateness is reported when more than 1 % of the steps fell > 2 ms behind (this
    # machine's load decides which; both are the launcher's contract)
    warned = 'warning: realtime run fell behind the wall clock' in res.stderr
    assert warned == (stats['steps_over_2ms'] > 0.01 * stats['steps']), (stats, res.stderr)
    print(f'realtime 1 s: {stats}')


@pytest.mark.slow
def test_static_friction_never_leaves_case_1_through_a_curve_entry(tmp_path):
    out = tmp_path / 'static'
    res = run_launcher(['--scenario', 'static_friction', '--duration', '1.0', '--out', str(out)])
    assert res.returncode == 0, res.stderr[-3000:]
    bag = open_bag(out / 'bag')
    case = named_scalars(bag, '/ssm/vehicle/tyre_state')['friction_case']
    assert len(case) == 1000 and np.all(case == 1)
    od = odometry(bag)
    front, _ = oval.axles(od.x, od.y, od.theta)
    # at ~2 m/s the front axle is well into the right curve (entry 0.7 m from A), where the
    # variable model drifts (test_closed_loop): static friction must hold there
    assert np.any(oval.in_curve(front[:, 0]) & (front[:, 1] > -0.3)), 'never reached the curve'
    assert np.max(np.abs(oval.distance(front[:, 0], front[:, 1]))) < 0.06
    m = json.loads((out / 'metrics.json').read_text())
    assert m['overall']['drift_count'] == 0 and m['drift_episodes'] == []


@pytest.mark.slow
def test_sync_latest_runs_the_closed_loop(tmp_path):
    out = tmp_path / 'latest_sync'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '1.0', '--param',
                        'controller.inputs.sync=latest', '--out', str(out)])
    assert res.returncode == 0, res.stderr[-3000:]
    counts = open_bag(out / 'bag').counts()
    assert counts['/ssm/controller/command'] == counts['/ssm/camera/image_raw'] == 1000
    od = odometry(open_bag(out / 'bag'))
    front, _ = oval.axles(od.x, od.y, od.theta)
    settled = od.t_ns >= 500_000_000
    assert np.max(np.abs(oval.distance(front[settled, 0], front[settled, 1]))) < 0.015  # on the tape
    overrides = (out / 'launch_overrides.yaml').read_text()
    assert 'latest' in overrides


@pytest.mark.slow
def test_param_tool_against_the_real_nodes(tmp_path):
    out = tmp_path / 'param'
    proc = start_launcher(['--scenario', 'low_speed', '--duration', '120', '--out', str(out)])
    try:
        wait_for_file_growth(next_bag_file(out), 500_000)     # readiness: the graph is running
        got = _tool('ssm_tools.param_tool', 'get', '/controller', 'kp', '--wait', '30')
        assert got.returncode == 0, got.stderr
        kp = float(got.stdout.split(':')[-1])
        changed = round(kp + 0.1, 6)
        res = _tool('ssm_tools.param_tool', 'set', '/controller', 'kp', str(changed), '--wait', '30')
        assert res.returncode == 0 and 'Set parameter successful' in res.stdout, (res.stdout, res.stderr)
        again = _tool('ssm_tools.param_tool', 'get', '/controller', 'kp', '--wait', '30')
        assert float(again.stdout.split(':')[-1]) == pytest.approx(changed)
        listed = _tool('ssm_tools.param_tool', 'list', '/vehicle_sim', '--wait', '30')
        assert listed.returncode == 0 and 'sim.physics_step' in listed.stdout, listed.stdout[-2000:]
        bad = _tool('ssm_tools.param_tool', 'set', '/controller', 'kp', '7.5', '--wait', '30')
        assert bad.returncode != 0 or 'Setting parameter failed' in bad.stdout, (bad.stdout, bad.stderr)
        code, _, stderr = stop(proc, signal.SIGINT, timeout=STOP_LIMIT_S + 30)
    finally:
        ensure_stopped(proc)
    assert code == 130, stderr


@pytest.mark.slow
def test_headless_command_line_matches_a_lockstep_run(default_run):
    cwd, _ = default_run
    res = _tool('ssm_bringup.headless', '--scenario', 'low_speed', '--duration', '1.0', '--seed', '3', '--json')
    assert res.returncode == 0, res.stderr
    lines = [line for line in res.stdout.splitlines() if line.strip()]
    assert len(lines) == 1, res.stdout
    summary = json.loads(lines[0])
    counts = open_bag(cwd / 'runs' / 'latest' / 'bag').counts()
    assert summary['steps'] == 1000 and summary['sim_s'] == pytest.approx(0.999)
    assert summary['frames'] == counts['/ssm/camera/image_raw']
    assert summary['commands'] == counts['/ssm/controller/command']
    assert summary['marker_samples'] == counts['/ssm/mocap/markers']
    bad = _tool('ssm_bringup.headless', '--scenario', 'low_speed', '--duration', '-1')
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
