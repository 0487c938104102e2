"""End to end, issue 7 "Bad parameters" (scenario files) and "Disk full or unwritable output
folder", through the launcher.

* a malformed scenario YAML, an unknown key or a bad value in it: exit 2, one line naming
  the file and the line, nothing started;
* an unwritable output folder, or one with too little room: exit 2 before anything starts;
* the disk filling up mid-run (a small tmpfs): the recorder stops with "No space left on
  device", the launcher stops the rest and exits 1 naming it, and the bag is repairable;
* the same write failure at the OS boundary without any privilege: the graph runs under
  RLIMIT_FSIZE, so the bag's write fails with EFBIG ("File too large") as a full disk's
  fails with ENOSPC; the same path (recorder stops, launcher exits 1, bag repairable).

The two tmpfs tests need mount privilege (root with CAP_SYS_ADMIN). Where mounting is
refused they skip with the reason printed (-ra) on a workstation, and FAIL under CI=true:
CI must give its container the privilege (README, Tests). The unwritable-folder and the
RLIMIT_FSIZE tests need nothing and run everywhere.
"""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from graph_runner import LAUNCHER, ensure_stopped, run_launcher, start_launcher
from ssm_bag.reader import open_bag
from ssm_bag.errors import BagTruncatedError

pytestmark = pytest.mark.e2e


@pytest.mark.parametrize('text,line,needle', [
    ('controller:\n  ros__parameters:\n    kp: 1.0\n   ki: 2.0\n', 4, 'malformed YAML'),
    ('vehicle_sim:\n  ros__parameters:\n    sim: {duration: 1.0\n', 4, 'malformed YAML'),
    ('controller:\n  ros__parameters:\n    kp: 1.0\n    kpp: 2.0\n', 4, 'kpp'),
    ('controller:\n  ros__parameters:\n    kp: .nan\n', 3, 'not a finite number'),
    ('vehicle_sim:\n  ros__parameters:\n    sim:\n      physics_step: -1.0\n', 4, 'allowed range'),
    ('camera:\n  ros__parameters:\n    seed: [1, 2]\n', 3, 'seed'),
    ('nosuchnode:\n  ros__parameters:\n    kp: 1.0\n', 3, 'nosuchnode'),
], ids=['indent', 'unclosed', 'unknown-key', 'nan', 'range', 'type', 'unknown-node'])
def test_bad_scenario_file_exits_2_naming_file_and_line(tmp_path, text, line, needle):
    scenario = tmp_path / 'broken.yaml'
    scenario.write_text(text)
    out = tmp_path / 'out'
    res = run_launcher(['--scenario', str(scenario), '--duration', '1', '--out', str(out)], timeout=60)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1, lines
    assert f'{scenario}:{line}:' in lines[0] and needle in lines[0], lines[0]
    assert not out.exists()
    print(lines[0])


def _cannot_mount(reason: str):
    """Skip (a workstation) or fail loudly (CI=true): a CI run must not hide this test."""
    if os.environ.get('CI', '').lower() == 'true':
        pytest.fail(f'{reason}; under CI=true this test must run: give the CI container mount '
                    f'privilege (root with CAP_SYS_ADMIN, e.g. docker run --cap-add SYS_ADMIN)')
    pytest.skip(f'{reason} (a CI run fails here instead of skipping)')


@contextmanager
def _tmpfs(path: Path, options: str):
    path.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        _cannot_mount('mounting a tmpfs needs root')
    res = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', str(path)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        _cannot_mount(f'mount -t tmpfs not permitted here: {res.stderr.strip()}')
    try:
        yield path
    finally:
        subprocess.run(['umount', '-l', str(path)], check=False)


def test_unwritable_output_folder_is_refused_before_start(tmp_path):
    if os.geteuid() == 0:
        # root ignores permission bits; sysfs refuses new entries to root too, with no
        # mount of our own (a read-only sysfs in a container refuses them as well)
        out = Path('/sys/kernel/ssm-test-run')
    else:
        (tmp_path / 'ro').mkdir()
        (tmp_path / 'ro').chmod(0o500)
        out = tmp_path / 'ro' / 'run'
    res = run_launcher(['--scenario', 'low_speed', '--duration', '1', '--out', str(out)], timeout=60)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert f'output folder {out} is not writable' in lines[0] and '--out' in lines[0], lines[0]


def test_too_little_free_space_is_refused_before_start(tmp_path):
    with _tmpfs(tmp_path / 'small', 'size=20m') as mnt:
        res = run_launcher(['--scenario', 'low_speed', '--duration', '1', '--out', str(mnt / 'run')],
                           timeout=60)
        lines = [line for line in res.stderr.splitlines() if line.strip()]
        assert res.returncode == 2 and len(lines) == 1, res.stderr
        assert 'MiB free under' in lines[0] and 'needs at least' in lines[0], lines[0]
        assert not (mnt / 'run' / 'bag').exists()


@pytest.mark.slow
def test_disk_full_mid_run_stops_the_recorder_cleanly_and_the_launcher_names_it(tmp_path):
    with _tmpfs(tmp_path / 'disk', 'size=240m') as mnt:
        out = mnt / 'run'
        proc = start_launcher(['--scenario', 'low_speed', '--duration', '60', '--out', str(out)])
        try:
            deadline = time.monotonic() + 120
            while not list((out / 'bag').glob('*.mcap')) if (out / 'bag').exists() else True:
                assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
                time.sleep(0.1)
            mcap = next((out / 'bag').glob('*.mcap'))
            while mcap.stat().st_size < 1_000_000:
                assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
                time.sleep(0.1)
            # fill the disk, leaving ~3 MB: the recorder runs out within a few chunks
            st = os.statvfs(mnt)
            ballast = mnt / 'ballast'
            with open(ballast, 'wb', buffering=0) as fh:
                left = st.f_bavail * st.f_frsize - 3_000_000
                block = b'\0' * (1 << 20)
                try:
                    while left > 0:
                        left -= fh.write(block[:min(left, len(block))])
                except OSError:
                    pass  # the recording got there first: the disk is full either way
            print(f'ballast leaves {os.statvfs(mnt).f_bavail * st.f_frsize} B free')
            t_full = time.monotonic()
            _, stderr = proc.communicate(timeout=90)
            took = time.monotonic() - t_full
        finally:
            ensure_stopped(proc)
        assert proc.returncode == 1, stderr
        # the recorder runs in the plant's process (the default), which ends with it
        assert 'node vehicle_sim (with recorder) ended with exit code 1' in stderr, stderr
        # the recorder says so in its log when the log still had room, the launcher when not
        assert ('No space left on device' in stderr or 'is full' in stderr) and \
            'scripts/bag repair' in stderr, stderr
        print(f'disk full: launcher exit 1 {took:.1f} s after the disk filled; stderr:\n{stderr}')
        ballast.unlink()
        with pytest.raises(BagTruncatedError, match='scripts/bag repair'):
            open_bag(out / 'bag')
        res = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'repair', str(out / 'bag')],
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stderr
        print(res.stdout)
        counts = open_bag(out / 'bag').counts()
        assert counts['/clock'] > 100, counts


def _limit_file_size():
    """In the launcher's child: every file it and its nodes write stops at 8 MB (EFBIG).

    Python ignores SIGXFSZ (and an ignored signal stays ignored across exec), so a write
    past the limit fails with OSError EFBIG instead of killing the process.
    """
    resource.setrlimit(resource.RLIMIT_FSIZE, (8_000_000, 8_000_000))


@pytest.mark.slow
def test_write_failure_mid_run_without_privilege_stops_cleanly_and_the_bag_repairs(tmp_path):
    out = tmp_path / 'run'
    cmd = LAUNCHER + ['--quiet', '--scenario', 'low_speed',
           '--duration', '60', '--out', str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=dict(os.environ),
                         stdin=subprocess.DEVNULL, preexec_fn=_limit_file_size)
    # ~17 MB per sim second: the bag reaches 8 MB after about half a second
    assert res.returncode == 1, res.stderr
    assert 'node vehicle_sim (with recorder) ended with exit code 1' in res.stderr, res.stderr
    assert 'File too large' in res.stderr and 'scripts/bag repair' in res.stderr, res.stderr
    mcap = next((out / 'bag').glob('*.mcap'))
    assert mcap.stat().st_size <= 8_000_000
    with pytest.raises(BagTruncatedError, match='scripts/bag repair'):
        open_bag(out / 'bag')
    fix = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'repair', str(out / 'bag')],
                         capture_output=True, text=True, timeout=120)
    assert fix.returncode == 0, fix.stderr
    counts = open_bag(out / 'bag').counts()
    # what was recorded before the failure is kept: the 1 kHz topics up to that point
    assert counts['/clock'] > 100 and counts['/ssm/vehicle/odom'] > 100, counts
