"""The README's rosbags example runs as written on a bag recorded here."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from graph_runner import run_launcher

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

README = Path(__file__).resolve().parents[2] / 'README.md'


def readme_example() -> str:
    text = README.read_text()
    block = text.split('<!-- readme-example:begin -->', 1)[1].split('<!-- readme-example:end -->', 1)[0]
    return re.search(r'```python\n(.*?)```', block, re.S).group(1)


def test_readme_rosbags_example_runs_as_written(tmp_path):
    out = tmp_path / 'runs' / 'example'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '2.2', '--out', str(out), '--no-analysis'])
    assert res.returncode == 0, res.stderr[-2000:]
    (tmp_path / 'runs' / 'latest').symlink_to('example')
    code = readme_example()
    assert "Path('runs/latest/bag')" in code  # the path the README promises
    run = subprocess.run([sys.executable, '-c', code], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == ['0.0', '1.0', '2.0']
    assert lines[0].startswith('  0.0 s  x = -0.500 m  y = -0.500 m')
