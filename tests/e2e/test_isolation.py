"""Three runs started at once in one shell's domain: three domains, three complete bags.

Before runs took a domain of their own, two runs side by side in one ``ROS_DOMAIN_ID`` both
exited 0 with every topic counted twice (``/clock: 8000/4000``), and a third stalled.
"""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from collections import defaultdict

import pytest

from ssm_bag.reader import find_mcap

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # starts the whole graph or a recorded run

AUTO_LAUNCHER = [sys.executable, '-m', 'ssm_bringup.launcher', '--quiet']  # --domain auto


def _topic_digests(bag_dir) -> dict[str, str]:
    from mcap.reader import make_reader
    d: dict[str, hashlib._Hash] = defaultdict(hashlib.sha256)
    with open(find_mcap(bag_dir), 'rb') as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=True):
            # the unstamped topic is logged at the newest /clock on arrival (test_determinism)
            stamp = b'' if channel.topic == '/ssm/controller/state' else \
                message.log_time.to_bytes(8, 'little')
            d[channel.topic].update(stamp + message.data)
    return {topic: h.hexdigest() for topic, h in d.items()}


def test_three_runs_at_once_get_three_domains_and_identical_complete_bags(tmp_path):
    outs = [tmp_path / f'run{i}' for i in range(3)]
    procs = [subprocess.Popen(AUTO_LAUNCHER + ['--duration', '1.0', '--seed', '11', '--no-analysis',
                                               '--out', str(out)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=dict(os.environ), stdin=subprocess.DEVNULL)
             for out in outs]
    results = [p.communicate(timeout=600) for p in procs]
    for p, (stdout, stderr) in zip(procs, results):
        assert p.returncode == 0, stderr[-3000:]
    domains = [json.loads((out / 'run.json').read_text())['ros_domain_id'] for out in outs]
    assert len(set(domains)) == 3, domains
    # this process holds its own domain (tests/conftest.py), so every run had to move, and said so
    assert all(str(os.environ['ROS_DOMAIN_ID']) != str(d) for d in domains)
    assert all('note: domain' in stderr for _, stderr in results)
    digests = []
    for out in outs:
        report = json.loads((out / 'bag' / 'recording_report.json').read_text())
        assert report['all_ok'], {t: e for t, e in report['topics'].items() if not e['ok']}
        assert report['topics']['/clock']['count'] == 1000
        assert report['topics']['/ssm/camera/image_raw']['count'] == 1000
        digests.append(_topic_digests(out / 'bag'))
    assert digests[0] == digests[1] == digests[2]
