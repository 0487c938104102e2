"""Helpers for end-to-end tests: run ``./scripts/run``'s launcher as a subprocess.

The subprocess runs in this test process's own DDS domain (``--domain env``: tests/conftest.py
reserved it with the launcher's lock files), so parallel test runs and a user's own graph on
the machine never see each other, and a test can inspect the graph on ``ROS_DOMAIN_ID``.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from ssm_bringup.processes import STOP_BUDGET_S

LAUNCHER = [sys.executable, '-m', 'ssm_bringup.launcher', '--domain', 'env']

#: After a stop signal the launcher ends every node within ``STOP_BUDGET_S`` (4.6 s, its
#: own deadlines: SIGTERM at 65 %, SIGKILL at 90 %), then cleans Fast DDS shared memory
#: (``fastdds shm clean``, a subprocess: 0.19-0.24 s at load 8.4 with
#: `/usr/bin/time fastdds shm clean`), writes run.json and exits, none of which the budget
#: bounds, and it notices a node's end only at its next poll. Measured whole stops (the
#: times test_faults_signals prints): 1.5-3.7 s at load ~10, up to 6.8 s at load 21 (the e2e
#: tier beside two busy processes and other engineers' runs on 2 cores, ~10 runnable tasks
#: per core). The margin, 4 s, covers that worst case with 1.8 s to spare; the
#: load-independent check is that no node needed SIGKILL (the tests read run.json).
STOP_MARGIN_S = 4.0
STOP_LIMIT_S = STOP_BUDGET_S + STOP_MARGIN_S


def run_launcher(args: list[str], timeout: float = 300.0) -> subprocess.CompletedProcess:
    """Run the launcher to completion; returns the completed process (text output)."""
    return subprocess.run(LAUNCHER + ['--quiet'] + args, capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ), stdin=subprocess.DEVNULL)


def start_launcher(args: list[str]) -> subprocess.Popen:
    """Start the launcher in the background (stdout/stderr captured)."""
    return subprocess.Popen(LAUNCHER + ['--quiet'] + args, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ),
                            stdin=subprocess.DEVNULL)


def wait_for_file_growth(path: Path, min_bytes: int, timeout: float = 120.0) -> None:
    """Block until ``path`` exists with at least ``min_bytes`` (the run is producing data)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.stat().st_size >= min_bytes:
            return
        time.sleep(0.2)
    raise TimeoutError(f'{path} did not reach {min_bytes} bytes in {timeout} s')


def node_pid(out: Path, executable: str) -> int:
    """PID of the process that runs node ``executable`` for the run in ``out``: the node's
    own, or the ``ssm_bringup.compose`` process that hosts it (the recorder is in the
    plant's unless the run has ``--recorder-process own``)."""
    marker = str(out / 'launch_overrides.yaml')
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            argv = (entry / 'cmdline').read_bytes().split(b'\0')
        except OSError:
            continue
        text = [a.decode(errors='replace') for a in argv]
        if marker not in text:
            continue
        hosted = 'ssm_bringup.compose' in text and '--nodes' in text and \
            executable in text[text.index('--nodes') + 1].split(',')
        if hosted or any(a.endswith('/' + executable) for a in text[:2]):
            return int(entry.name)
    raise LookupError(f'no process {executable} for {out}')


def stop(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 30.0) -> tuple[int, str, str]:
    """Send ``sig`` and wait; returns (exit code, stdout, stderr)."""
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def ensure_stopped(proc: subprocess.Popen) -> None:
    """Kill a launcher a test left running (after a failure) and reap it."""
    if proc.poll() is None:
        proc.kill()
        proc.communicate()


def next_bag_file(out):
    """Path of the run's .mcap (the recorder names it after the bag folder)."""
    bag = out / 'bag'
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        files = list(bag.glob('*.mcap')) if bag.exists() else []
        if files:
            return files[0]
        time.sleep(0.2)
    raise TimeoutError(f'no .mcap appeared in {bag}')
