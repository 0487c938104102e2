"""End to end: scripts/topic echo receives a message on every topic of a running graph."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from graph_runner import next_bag_file, start_launcher, stop, wait_for_file_growth

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

TOPICS = ['/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
          '/ssm/vehicle/status', '/ssm/camera/image_raw', '/ssm/camera/camera_info',
          '/ssm/controller/command', '/ssm/controller/log', '/ssm/controller/state',
          '/ssm/mocap/markers', '/ssm/mocap/progress', '/ssm/recorder/progress']


def test_echo_once_on_every_topic(tmp_path):
    out = tmp_path / 'echo'
    proc = start_launcher(['--scenario', 'low_speed', '--duration', '600', '--out', str(out)])
    echoes: dict[str, subprocess.Popen] = {}
    try:
        wait_for_file_growth(next_bag_file(out), 500_000)
        echoes = {t: subprocess.Popen([sys.executable, '-m', 'ssm_tools.topic_tool', 'echo', t, '--once',
                                       '--no-arr', '--wait', '30'],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                      env=dict(os.environ)) for t in TOPICS}
        results = {t: p.communicate(timeout=120) + (p.returncode,) for t, p in echoes.items()}
    finally:
        for p in echoes.values():
            if p.poll() is None:
                p.kill()
        code, _, err = stop(proc)
    for topic, (stdout, stderr, rc) in results.items():
        assert rc == 0, (topic, stderr)
        assert stdout.rstrip().endswith('---'), (topic, stdout[-300:])
    assert 'sec:' in results['/clock'][0]
    assert 'encoding: mono8' in results['/ssm/camera/image_raw'][0]
    assert '<sequence type: uint8' in results['/ssm/camera/image_raw'][0]  # --no-arr
    assert code == 130, err
