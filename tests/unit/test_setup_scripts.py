"""The two commands of the README set up once, then reuse the environment (issue 2)."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_second_setup_reinstalls_and_rebuilds_nothing():
    # the suite itself runs inside a set-up, so this is at least the second call
    start = time.monotonic()
    res = subprocess.run(['bash', '-c', 'source scripts/lib/bootstrap.sh && python -c "import rclpy, ssm_bringup"'],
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
    for name in ('run', 'test', 'analyze', 'compare', 'bag', 'topic', 'param', 'bench'):
        path = ROOT / 'scripts' / name
        assert path.is_file() and os.access(path, os.X_OK), name


def _bash(script: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(['bash', '-c', script], cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=120)


def test_sourcing_leaves_the_callers_shell_options_as_they_were():
    # README: "source scripts/lib/bootstrap.sh" in an interactive shell; leaving errexit on
    # there would close the user's terminal at the next failing command
    res = _bash('set +euo pipefail; source scripts/lib/bootstrap.sh; echo "rc=$?"; false; '
                'echo "after false, options [$-] $(set -o | grep -E "^(errexit|nounset|pipefail)" | tr -s " \\t" " " | tr "\\n" ";")"',
                dict(os.environ))
    assert 'rc=0' in res.stdout, res.stderr
    assert 'after false' in res.stdout, res.stdout
    assert 'errexit off;nounset off;pipefail off;' in res.stdout, res.stdout
    res = _bash('set -eu; source scripts/lib/bootstrap.sh; set -o | grep -E "^(errexit|nounset)"',
                dict(os.environ))
    assert res.stdout.split() == ['errexit', 'on', 'nounset', 'on'], res.stdout + res.stderr


def _fake_path(tmp_path: Path, python_script: str) -> tuple[dict[str, str], str]:
    """An environment whose PATH has the tools the set-up needs and a fake Python."""
    fake = tmp_path / 'bin'
    fake.mkdir()
    for tool in ('sha256sum', 'cut', 'flock', 'cat', 'dirname', 'find', 'sort', 'xargs', 'grep'):
        found = subprocess.run(['bash', '-c', f'command -v {tool}'], capture_output=True,
                               text=True).stdout.strip()
        (fake / tool).symlink_to(found)
    for py in ('python3', 'python3.10', 'python3.11', 'python3.12'):
        (fake / py).write_text(python_script)
        (fake / py).chmod(0o755)
    env = {'PATH': str(fake), 'HOME': str(tmp_path), 'SSM_VENV': str(tmp_path / 'venv')}
    bash = subprocess.run(['bash', '-c', 'command -v bash'], capture_output=True,
                          text=True).stdout.strip()
    return env, bash


def test_a_failed_setup_returns_2_to_a_shell_and_exits_2_from_a_script(tmp_path):
    env, bash = _fake_path(tmp_path, '#!/bin/sh\nexit 1\n')  # no usable Python
    res = subprocess.run([bash, '-c', 'source scripts/lib/bootstrap.sh; echo "rc=$? shell alive"; '
                          'echo "PATH=$PATH"'],
                         cwd=ROOT, capture_output=True, text=True, env=env, timeout=60)
    assert 'rc=2 shell alive' in res.stdout, res.stdout + res.stderr
    assert f'PATH={env["PATH"]}\n' in res.stdout  # not left pointing at a half-made venv
    assert 'no Python 3.10-3.12 found' in res.stderr and 'SSM_PYTHON=' in res.stderr
    res = subprocess.run([bash, str(ROOT / 'scripts' / 'test'), '--version'], cwd=ROOT,
                         capture_output=True, text=True, env=env, timeout=60)
    assert res.returncode == 2 and 'pytest' not in res.stdout, res.stdout + res.stderr


def test_a_failing_step_stops_the_setup_even_when_source_is_left_of_and(tmp_path):
    # a Python that passes the version check but cannot make a venv; bash ignores set -e in
    # a subshell on the left of &&, so the set-up must be a process of its own
    env, bash = _fake_path(tmp_path, '#!/bin/sh\n[ "$1" = -c ] && exit 0\nexit 1\n')
    res = subprocess.run([bash, '-c', 'source scripts/lib/bootstrap.sh && echo continuing; '
                          'echo "rc=$?"'], cwd=ROOT, capture_output=True, text=True, env=env,
                         timeout=60)
    assert 'continuing' not in res.stdout and 'set-up failed' in res.stderr, res.stdout + res.stderr
    assert 'a set-up step failed' in res.stderr  # names the failing command
    assert not (tmp_path / 'venv' / '.ssm-requirements').exists()  # no stamp: retried next time


def test_a_failing_workspace_setup_script_fails_the_source(tmp_path):
    root = tmp_path / 'root'  # a checkout whose set-up succeeds but whose setup.bash fails
    (root / 'scripts' / 'lib').mkdir(parents=True)
    (root / 'scripts' / 'lib' / 'bootstrap.sh').write_text(
        (ROOT / 'scripts' / 'lib' / 'bootstrap.sh').read_text())
    (root / 'scripts' / 'lib' / 'setup_env.sh').write_text('exit 0\n')
    (root / 'ros2_ws' / 'install').mkdir(parents=True)
    (root / 'ros2_ws' / 'install' / 'setup.bash').write_text('return 1\n')
    res = subprocess.run(['bash', '-c', f'set -euo pipefail; source {root}/scripts/lib/bootstrap.sh; '
                          'echo "script continued"'], capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and 'script continued' not in res.stdout, res.stdout + res.stderr
    assert 'setup.bash failed' in res.stderr


def test_the_callers_pipefail_is_restored_even_with_set_P():
    # set -P puts a 'P' in $-, which an earlier version took for its own pipefail marker
    res = _bash('set -P; set +o pipefail; source scripts/lib/bootstrap.sh; '
                'shopt -qo pipefail && echo pipefail-on || echo pipefail-off', dict(os.environ))
    assert 'pipefail-off' in res.stdout, res.stdout + res.stderr


def test_ci_runs_property_tests_derandomized():
    # CI must be reproducible: hypothesis' built-in 'ci' profile (loaded when CI is set)
    res = subprocess.run([sys.executable, '-c', 'from hypothesis import settings; '
                          'print(settings.default.derandomize)'],
                         env=dict(os.environ, CI='true'), capture_output=True, text=True,
                         timeout=60)
    assert res.stdout.strip() == 'True', res.stdout + res.stderr


def test_a_ready_venv_is_taken_without_starting_a_python(tmp_path):
    # every command sources the set-up: with the venv ready it starts no Python of its own
    # (a pyenv shim costs ~0.1 CPU s); SSM_PYTHON asks for the interpreter to be picked anew
    started = tmp_path / 'started'
    env, bash = _fake_path(tmp_path, f'#!/bin/sh\necho "$0" >> {started}\nexit 1\n')
    env['SSM_VENV'] = os.environ.get('VIRTUAL_ENV') or str(ROOT / '.venv')
    setup = [bash, str(ROOT / 'scripts' / 'lib' / 'setup_env.sh')]
    res = subprocess.run(setup, cwd=ROOT, capture_output=True, text=True, env=env, timeout=120)
    assert res.returncode == 0 and not started.exists(), res.stderr
    res = subprocess.run(setup, cwd=ROOT, capture_output=True, text=True, timeout=120,
                         env={**env, 'SSM_PYTHON': str(tmp_path / 'bin' / 'python3.11')})
    assert started.read_text().startswith(str(tmp_path / 'bin' / 'python3.11')), res.stderr
