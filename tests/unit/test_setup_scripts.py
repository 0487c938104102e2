"""The two commands of the README set up once, then reuse the environment (issue 2)."""
from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_second_setup_reinstalls_and_rebuilds_nothing():
    # the suite itself runs inside a set-up, so this is at least the second call
    start = time.monotonic()
    res = subprocess.run(['bash', '-c', 'source scripts/lib/bootstrap.sh && python -c "import rclpy, ssm_tools"'],
                         cwd=ROOT, capture_output=True, text=True, env=dict(os.environ), timeout=120)
    elapsed = time.monotonic() - start
    assert res.returncode == 0, res.stderr
    assert '[ssm-setup]' not in res.stderr, res.stderr  # nothing to install or build
    print(f'set-up overhead with nothing changed: {elapsed:.2f} s')


def test_ci_runs_exactly_the_readme_test_command():
    ci = (ROOT / '.ci' / 'run').read_text()
    commands = [line for line in ci.splitlines() if line.strip() and not line.lstrip().startswith('#')]
    assert commands[-1].strip() == 'exec ./scripts/test'
    assert './scripts/test' in (ROOT / 'README.md').read_text()


def test_scripts_are_executable():
    for name in ('run', 'test', 'analyze', 'compare', 'bag', 'topic', 'bench'):
        path = ROOT / 'scripts' / name
        assert path.is_file() and os.access(path, os.X_OK), name
