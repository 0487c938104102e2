"""ssm_bench.take (issue 17): a publisher and a batch subscriber process; every message taken."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.e2e


def test_take_bench_counts_every_message_and_reports_cpu(ros_domain):
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    res = subprocess.run([sys.executable, '-m', 'ssm_bench.take', '--steps', '300',
                          '--mode', 'batch'], capture_output=True, text=True, timeout=180, env=env)
    assert res.returncode == 0, res.stderr
    fig = json.loads(res.stdout.strip().splitlines()[-1])
    assert fig['mode'] == 'batch' and fig['messages'] == fig['expected'] == 300 * 6
    assert fig['cpu_s'] > 0 and fig['cpu_us_per_msg'] > 0
