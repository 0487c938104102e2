"""Realtime through the launcher on a loaded machine: it degrades like a robot, not a queue.

With every input kept (depth 1000), a realtime controller that fell behind worked through
seconds of stale frames and the car left the tape (front RMS 3.6 m, worst lag 1.9 s). Now
the camera and controller keep only the newest input, and ``--realtime-factor 0.5`` gives a
slow machine the time it needs: beside two busy processes the car stays on the tape.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from graph_runner import run_launcher

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # starts the whole graph or a recorded run

BUSY = [sys.executable, '-c', 'while True: pass']


@pytest.fixture(scope='module')
def loaded_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('realtime') / 'run'
    busy = [subprocess.Popen(BUSY) for _ in range(2)]
    try:
        res = run_launcher(['--scenario', 'high_speed', '--duration', '3', '--seed', '1',
                            '--realtime-factor', '0.5', '--out', str(out)], timeout=300)
    finally:
        for p in busy:
            p.kill()
            p.wait()
    assert res.returncode == 0, res.stderr[-3000:]
    return out, res


def test_the_car_stays_on_the_tape_at_half_speed_beside_two_busy_processes(loaded_run):
    out, _ = loaded_run
    m = json.loads((out / 'metrics.json').read_text())
    lap = m['laps'][0]
    # the tape is 20 mm wide; the high-speed run in lockstep has 9 mm straight / 18 mm curve RMS
    assert lap['front_rms_straight'] < 0.03 and lap['front_rms_curve'] < 0.05, lap
    assert m['overall']['front_max'] < 0.1, m['overall']  # never lost: the arm sees 6 cm either side


def test_the_run_reports_its_control_rate_latency_and_skipped_frames(loaded_run):
    out, res = loaded_run
    stats = json.loads((out / 'run.json').read_text())['plant']
    assert stats['mode'] == 'realtime' and stats['realtime_factor'] == 0.5
    assert stats['steps'] == 3000
    # sim.realtime_factor paces the plant: 3 sim s at 0.5 cannot take less than 6 wall s
    # (a lower bound only: a loaded machine may be slower, and then counts late steps)
    assert stats['stepping_wall_s'] >= 0.99 * stats['sim_s'] / 0.5, stats
    # the acting command is typically a few frames old (the controller answers the newest
    # frame), never the seconds of backlog of a queue (1.9 s before); measured beside two busy
    # processes with the machine at load 16: p50 9 ms, p99 160 ms
    assert 1 <= stats['command_age_p50_ms'] <= 25, stats
    assert stats['command_age_max_ms'] <= 500, stats
    assert 0 < stats['control_rate_hz'] <= 1000
    # answered + skipped frames = the frames up to the newest answered one, at most one a step
    answered = round(stats['control_rate_hz'] * stats['sim_s'])
    assert 0 <= stats['frames_skipped'] and answered + stats['frames_skipped'] <= stats['steps'] + 1
    assert 'control:' in res.stdout and 'frames skipped' in res.stdout
