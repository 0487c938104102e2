"""End to end: the CI form of ./scripts/bench runs and reports every figure.

Thresholds are reported by the bench (PASS / FAIL column), never asserted here: this
test only keeps the bench from rotting. No timed assertions.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.e2e

FIGURES = {
    'lockstep': ('rtf', 'wall_s', 'launcher_wall_s', 'frames_missing', 'messages_missing', 'cpu_per_sim_s',
                 'cpu_s.total', 'cpu_s.vehicle_sim+recorder', 'cpu_s.camera', 'cpu_s.controller',
                 'cpu_s.mocap'),
    'compose': ('rtf', 'wall_s', 'frames_missing', 'messages_missing', 'cpu_s.graph', 'cpu_per_sim_s'),
    'realtime': ('camera_rate_hz', 'late_frames', 'lost_frames', 'worst_lag_ms',
                 'share_steps_over_2ms_pct', 'cpu_s.total'),
    'components': ('render_us_per_frame', 'detect_us_per_frame', 'plant_us_per_sim_ms',
                   'recorder_msgs_per_s', 'recorder_mb_per_s'),
    'headless': ('rtf', 'rtf_cpu', 'wall_s'),
    'floor': ('steps_per_s', 'rtf_bound', 'cpu_per_sim_s', 'cpu_us_per_step.plant',
              'cpu_us_per_step.camera', 'cpu_us_per_step.controller', 'cpu_us_per_step.mocap',
              'cpu_us_per_step.recorder'),
    'record': ('rtf_record', 'rtf_no_record', 'rtf_ratio', 'cpu_per_sim_s_record',
               'cpu_per_sim_s_no_record', 'recorder_cpu_per_sim_s', 'rtf_record_own',
               'rtf_ratio_own', 'cpu_per_sim_s_record_own', 'recorder_cpu_per_sim_s_own',
               'bag_mb_per_sim_s'),
    # record_cost's share_* figures appear only when recording cost something measurable
    'record_cost': ('rtf_record', 'rtf_no_record', 'rtf_no_image', 'rtf_plant_only',
                    'cost_s_per_sim_s_record', 'cost_s_per_sim_s_no_image',
                    'cost_s_per_sim_s_plant_only', 'rtf_ratio', 'rtf_ratio_no_image',
                    'cpu_ratio', 'recording_cpu_per_sim_s', 'recording_cpu_plant_main',
                    'recording_cpu_plant_dds', 'recording_cpu_plant_bag_flush',
                    'recording_cpu_plant_other', 'recording_cpu_other_processes'),
    'analysis': ('wall_s', 'cpu_s', 'wall_per_sim_s', 'data_cpu_s', 'load_cpu_s',
                 'read_floor_cpu_s'),
    'e2e': ('e2e_wall_s', 'stepping_wall_s', 'graph_wall_s', 'startup_and_stop_s',
            'analysis_and_launcher_s', 'e2e_excess_s'),
    'playback': ('lockstep_rtf', 'lockstep_missing', 'lockstep_bytes_identical', 'rate1_wall_s',
                 'rate2_wall_s', 'rate2_over_rate1'),
    'foxglove': tuple(f'{name}{suffix}' for suffix in ('', '_no_record') for name in (
        'rtf_without', 'rtf_with', 'rtf_ratio', 'cpu_per_sim_s_without', 'cpu_per_sim_s_with',
        'view_cpu_per_sim_s', 'client_messages')),
    'sweep': ('one_worker_rtf', 'throughput_1', 'throughput_w', 'scaling', 'overhead_pct'),
}
#: analysis figures that need the pre-issue-17 commit (absent in a clone without it)
AGAINST_REF = ('ref_wall_s', 'ref_cpu_s', 'ref_data_cpu_s', 'speedup_wall', 'speedup_cpu',
               'speedup_data_cpu', 'metrics_differ')


@pytest.mark.slow
def test_short_bench_writes_every_figure_and_compares(tmp_path):
    out = tmp_path / 'bench'
    cmd = [sys.executable, '-m', 'ssm_bench.bench', '--short', '--duration', '1.0', '--out', str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=dict(os.environ),
                         stdin=subprocess.DEVNULL)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-3000:]
    data = json.loads((out / 'bench.json').read_text())
    for section, names in FIGURES.items():
        figs = data['figures'][section]
        for name in names:
            assert name in figs, (section, name, sorted(figs))
            assert set(figs[name]) >= {'median', 'min', 'max', 'n'}
    assert data['machine']['nproc'] >= 1 and data['machine']['cpu_model'] is not None
    have_ref = not data['settings']['ref_unavailable']
    for name in AGAINST_REF:
        assert (name in data['figures']['analysis']) == have_ref, (name, data['settings'])
    assert not have_ref or data['figures']['analysis']['metrics_differ']['max'] == 0
    for key, t in data['targets'].items():
        if not have_ref and key.split('.')[1] in AGAINST_REF:
            assert t['verdict'] == 'not measured', (key, t)
            continue
        assert t['verdict'] in ('PASS', 'FAIL'), (key, t)
    assert 'PASS' in res.stdout or 'FAIL' in res.stdout
    # --compare against a doctored copy: the old headless rtf 1000x the measured one (now
    # 99.9 % lower: worse), the old wall time 1000x (now 99.9 % lower: better). Machine noise
    # cannot move a figure by that much, nor hide it; the other figures may or may not move.
    old = json.loads((out / 'bench.json').read_text())
    head = old['figures']['headless']
    head['rtf']['median'] *= 1000
    head['wall_s']['median'] *= 1000
    doctored = tmp_path / 'old.json'
    doctored.write_text(json.dumps(old))
    res2 = subprocess.run([sys.executable, '-m', 'ssm_bench.bench', '--short', '--only', 'headless',
                           '--duration', '0.5', '--out', str(tmp_path / 'b2'),
                           '--compare', str(doctored)],
                          capture_output=True, text=True, timeout=300, env=dict(os.environ),
                          stdin=subprocess.DEVNULL)
    assert res2.returncode == 0, res2.stderr[-3000:]
    assert f'compared with {doctored}' in res2.stdout
    moved = json.loads((tmp_path / 'b2' / 'bench.json').read_text())['compare']['moved']
    flagged = {line.split(':')[0]: line for line in moved}
    assert flagged['headless.rtf'].endswith('(worse)'), moved
    assert flagged['headless.wall_s'].endswith('(better)'), moved
    for line in moved:
        assert f'  {line}' in res2.stdout   # printed as well as written


def test_floor_refuses_a_run_too_short_to_measure():
    res = subprocess.run([sys.executable, '-m', 'ssm_bench.floor', '--steps', '5'],
                         capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert res.returncode == 2 and '--steps must be at least 10, got 5' in res.stderr


@pytest.mark.parametrize('bad', [['--compare', '/nonexistent/bench.json'], ['--repeat', '0'],
                                 ['--duration', '-1']])
def test_bad_arguments_are_refused_before_any_run(tmp_path, bad):
    if bad[0] == '--compare':
        garbage = tmp_path / 'bench.json'
        garbage.write_text('{"not": "a bench"')
        for path in ('/nonexistent/bench.json', str(garbage)):
            res = subprocess.run([sys.executable, '-m', 'ssm_bench.bench', '--compare', path,
                                  '--out', str(tmp_path / 'b')], capture_output=True, text=True,
                                 timeout=60, stdin=subprocess.DEVNULL)
            assert res.returncode == 2 and 'not a readable bench.json' in res.stderr, res.stderr
        assert not (tmp_path / 'b').exists()
        return
    res = subprocess.run([sys.executable, '-m', 'ssm_bench.bench', *bad, '--out', str(tmp_path / 'b')],
                         capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    assert res.returncode == 2 and '--repeat must be >= 1' in res.stderr, res.stderr
