"""Realtime through the launcher on a loaded machine: it degrades like a robot, not a queue.

With every input kept (depth 1000), a realtime controller that fell behind worked through
seconds of stale frames and the car left the tape (front RMS 3.6 m, worst lag 1.9 s). Now
the camera and controller keep only the newest input, and ``--realtime-factor`` gives a
slow machine the time it needs: beside two busy processes the car stays on the tape.

The factor is half what the machine can do at the moment: a short lockstep run beside the
same busy processes measures the graph's real-time factor R, and the realtime run is paced at
``min(0.5, R / 2)``, so the plant always leaves the graph twice the time it needed. A fixed
0.5 lost the tape when the machine had fewer free cycles than the test assumed (the e2e tier
run beside two more busy processes: command age p99 161 ms, front RMS on the curves 0.94 m).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from graph_runner import run_launcher

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # starts the whole graph or a recorded run

BUSY = [sys.executable, '-c', 'while True: pass']
#: the realtime run's pacing against the lockstep graph's own speed beside the same load
HEADROOM = 2.0


def _factor(lockstep_rtf: float) -> float:
    """``min(0.5, R / HEADROOM)``, rounded down to 0.01 (the parameter's lowest value)."""
    return max(0.01, math.floor(min(0.5, lockstep_rtf / HEADROOM) * 100) / 100)


@pytest.fixture(scope='module')
def loaded_run(tmp_path_factory):
    base = tmp_path_factory.mktemp('realtime')
    busy = [subprocess.Popen(BUSY) for _ in range(2)]
    try:
        probe = run_launcher(['--scenario', 'high_speed', '--duration', '1', '--seed', '1',
                              '--no-record', '--no-analysis', '--out', str(base / 'probe')],
                             timeout=300)
        assert probe.returncode == 0, probe.stderr[-3000:]
        rtf = json.loads((base / 'probe' / 'run.json').read_text())['plant']['rtf']
        factor = _factor(rtf)
        out = base / 'run'
        res = run_launcher(['--scenario', 'high_speed', '--duration', '3', '--seed', '1',
                            '--realtime-factor', str(factor), '--out', str(out)],
                           timeout=120 + 3 / factor * 3)
    finally:
        for p in busy:
            p.kill()
            p.wait()
    assert res.returncode == 0, res.stderr[-3000:]
    print(f'lockstep RTF beside the busy processes {rtf:.3f}: realtime factor {factor:g}')
    return out, res, factor


def test_the_factor_is_half_the_measured_speed_at_most_one_half():
    assert _factor(2.0) == 0.5 and _factor(1.0) == 0.5
    assert _factor(0.7) == 0.35 and _factor(0.333) == 0.16 and _factor(0.001) == 0.01


def test_the_car_stays_on_the_tape_beside_two_busy_processes(loaded_run):
    out, _, _ = loaded_run
    m = json.loads((out / 'metrics.json').read_text())
    lap = m['laps'][0]
    # the tape is 20 mm wide; the high-speed run in lockstep has 9 mm straight / 18 mm curve RMS
    assert lap['front_rms_straight'] < 0.03 and lap['front_rms_curve'] < 0.05, lap
    assert m['overall']['front_max'] < 0.1, m['overall']  # never lost: the arm sees 6 cm either side


def test_the_run_reports_its_control_rate_latency_and_skipped_frames(loaded_run):
    out, res, factor = loaded_run
    stats = json.loads((out / 'run.json').read_text())['plant']
    assert stats['mode'] == 'realtime' and stats['realtime_factor'] == factor
    assert stats['steps'] == 3000
    # sim.realtime_factor paces the plant: 3 sim s at F cannot take less than 3 / F wall s
    # (a lower bound only: a loaded machine may be slower, and then counts late steps)
    assert stats['stepping_wall_s'] >= 0.99 * stats['sim_s'] / factor, stats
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
