"""The recorder as a process: SIGINT and SIGTERM close the bag cleanly (metadata written)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.node


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_signal_closes_bag(tmp_path, sig, ros_domain):
    import ssm_bag as bag
    out = tmp_path / 'bag'
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    proc = subprocess.Popen([sys.executable, '-m', 'ssm_recorder.node', '--ros-args',
                             '-p', f'output_dir:={out}'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while not list(out.glob('*.mcap')) and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        time.sleep(0.3)  # subscriptions created after the file
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, stderr
    assert (out / 'metadata.yaml').exists() and (out / 'recording_report.json').exists()
    assert '/ssm/vehicle/odom' in stdout  # the per-topic summary
    b = bag.open_bag(out)
    assert set(b.topics()) >= {'/clock', '/ssm/camera/camera_info', '/ssm/mocap/markers'}


def test_existing_output_is_refused(tmp_path, ros_domain):
    out = tmp_path / 'bag'
    out.mkdir()
    (out / 'old.mcap').write_bytes(b'x')
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    res = subprocess.run([sys.executable, '-m', 'ssm_recorder.node', '--ros-args',
                          '-p', f'output_dir:={out}'], env=env, capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 1 and 'refusing to overwrite' in res.stderr
    assert (out / 'old.mcap').read_bytes() == b'x'
