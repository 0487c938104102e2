"""The camera core is ROS-free: importing it loads no rclpy."""
from __future__ import annotations

import subprocess
import sys


def test_importing_the_camera_core_loads_no_ros():
    code = ('import sys, ssm_camera.core.render, ssm_bench.render; '
            'bad = [m for m in sys.modules if m.split(".")[0] == "rclpy"]; '
            'print(bad); sys.exit(1 if bad else 0)')
    res = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stdout + res.stderr
