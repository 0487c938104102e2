"""End to end, issue 13: ``scripts/sweep`` on an embedded LocalCluster and on a real Dask
cluster (``dask scheduler`` + ``dask worker`` processes on 127.0.0.1), a worker killed
mid-sweep, an interrupted sweep resumed. Every variant must give the local run's
results.csv byte for byte. Points are 1 s of sim time.
"""
from __future__ import annotations

import csv
import json
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e

SPEC = """\
scenario: high_speed
duration: 1.0
seeds: [1]
grid:
  controller.rear_ratio: [-2.0, -0.5]
  top_speed: [2.0, 3.0]
stability: {skip_laps: 0}
"""
DASK = str(Path(sys.executable).parent / 'dask')


def _sweep(spec: Path, out: Path, *extra: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'ssm_sweep.cli', str(spec), '--out', str(out),
                           '--quiet', *extra], capture_output=True, text=True, timeout=timeout)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@pytest.fixture(scope='module')
def spec_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp('spec') / 'four.yaml'
    p.write_text(SPEC)
    return p


@pytest.fixture(scope='module')
def local(spec_file, tmp_path_factory) -> Path:
    """The 4-point sweep on the embedded LocalCluster (2 workers)."""
    out = tmp_path_factory.mktemp('local') / 'sweep'
    r = _sweep(spec_file, out, '--workers', '2')
    assert r.returncode == 0, r.stderr
    return out


class Cluster:
    """A ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1."""

    def __init__(self, workers: int) -> None:
        port = _free_port()
        self.address = f'tcp://127.0.0.1:{port}'
        self.scheduler = subprocess.Popen([DASK, 'scheduler', '--host', '127.0.0.1', '--port',
                                           str(port), '--no-dashboard'],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.workers = [subprocess.Popen([DASK, 'worker', self.address, '--nthreads', '1',
                                          '--no-nanny', '--no-dashboard'],
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                        for _ in range(workers)]
        self._wait_ready(len(self.workers))

    def _wait_ready(self, n: int) -> None:
        from distributed import Client
        deadline = time.monotonic() + 90
        while True:
            try:
                with Client(self.address, timeout='5s') as c:
                    c.wait_for_workers(n, timeout=max(1.0, deadline - time.monotonic()))
                    return
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)

    def stop(self) -> None:
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                p.terminate()
        for p in [*self.workers, self.scheduler]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _wait_for_points(out: Path, n: int, proc: subprocess.Popen, timeout: float = 180) -> None:
    deadline = time.monotonic() + timeout
    while len(list((out / 'points').glob('*/metrics.json'))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, 'no point finished in time'
        time.sleep(0.05)


@pytest.mark.slow
def test_local_sweep_writes_every_output(local):
    rows = list(csv.DictReader((local / 'results.csv').open()))
    assert [(r['controller.rear_ratio'], r['top_speed']) for r in rows] == [
        ('-2.0', '2.0'), ('-2.0', '3.0'), ('-0.5', '2.0'), ('-0.5', '3.0')]
    by = {(r['controller.rear_ratio'], r['top_speed']): r for r in rows}
    # the paper's ratio tracks at 2 m/s; -0.5 steers too little, the arm runs to its limit and
    # the tape is lost in the first curve: that point ends early
    assert by[('-2.0', '2.0')]['status'] == 'stable'
    lost = by[('-0.5', '3.0')]
    assert lost['status'] == 'lost_tape' and float(lost['sim_time_s']) < 0.9
    assert 'wall' not in (local / 'results.csv').read_text().splitlines()[0]
    for r in rows:
        d = local / 'points' / r['id']
        assert json.loads((d / 'metrics.json').read_text())['status'] == r['status']
        assert 'ros__parameters' in (d / 'params.yaml').read_text()
    record = json.loads((local / 'sweep.json').read_text())
    assert record['complete'] and record['points_done'] == 4
    assert sum(record['counts'].values()) == 4 and len(record['engine']['workers']) == 2
    assert (local / 'maps' / 'stability_map.png').stat().st_size > 10_000
    assert (local / 'maps' / 'critical_speed.png').is_file()
    assert len((local / 'timings.csv').read_text().splitlines()) == 5


@pytest.mark.slow
def test_a_dask_cluster_gives_the_same_results_byte_for_byte(spec_file, local, tmp_path):
    cluster = Cluster(workers=2)
    try:
        r = _sweep(spec_file, tmp_path / 'sweep', '--scheduler', cluster.address)
        assert r.returncode == 0, r.stderr
    finally:
        cluster.stop()
    assert (tmp_path / 'sweep' / 'results.csv').read_bytes() == (local / 'results.csv').read_bytes()
    record = json.loads((tmp_path / 'sweep' / 'sweep.json').read_text())
    assert record['engine']['kind'] == 'cluster' and record['engine']['address'] == cluster.address


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_nothing(spec_file, local, tmp_path):
    cluster = Cluster(workers=2)
    out = tmp_path / 'sweep'
    try:
        proc = subprocess.Popen([sys.executable, '-m', 'ssm_sweep.cli', str(spec_file), '--out',
                                 str(out), '--quiet', '--scheduler', cluster.address],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait_for_points(out, 1, proc)
        victim = cluster.workers[0]
        victim.send_signal(signal.SIGKILL)
        victim.wait(timeout=10)
        _stdout, stderr = proc.communicate(timeout=240)
        assert proc.returncode == 0, stderr
    finally:
        cluster.stop()
    assert victim.returncode == -signal.SIGKILL
    assert (out / 'results.csv').read_bytes() == (local / 'results.csv').read_bytes()


@pytest.mark.slow
def test_an_interrupted_sweep_keeps_its_points_and_resumes(spec_file, local, tmp_path):
    out = tmp_path / 'sweep'
    # started with SIGINT ignored, as a shell starts a script's background commands: the
    # sweep must still stop on it (it installs its own handler, as the launcher does)
    proc = subprocess.Popen([sys.executable, '-m', 'ssm_sweep.cli', str(spec_file), '--out',
                             str(out), '--quiet', '--workers', '1'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    _wait_for_points(out, 1, proc)
    proc.send_signal(signal.SIGINT)
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert '--resume' in stderr
    kept = {p.parent.name: p.stat().st_mtime_ns for p in (out / 'points').glob('*/metrics.json')}
    rows = (out / 'results.csv').read_text().splitlines()
    assert 1 <= len(kept) < 4 and len(rows) == 1 + len(kept)
    assert not json.loads((out / 'sweep.json').read_text())['complete']
    # without --resume the folder is refused; with it only the missing points run
    again = _sweep(spec_file, out, '--workers', '1')
    assert again.returncode == 2 and 'already holds a sweep' in again.stderr
    r = _sweep(spec_file, out, '--workers', '1', '--resume')
    assert r.returncode == 0, r.stderr
    assert {k: (out / 'points' / k / 'metrics.json').stat().st_mtime_ns for k in kept} == kept
    assert (out / 'results.csv').read_bytes() == (local / 'results.csv').read_bytes()


def test_an_unreachable_scheduler_is_named_within_10_s(spec_file, tmp_path):
    address = f'tcp://127.0.0.1:{_free_port()}'
    t0 = time.monotonic()
    r = _sweep(spec_file, tmp_path / 'sweep', '--scheduler', address, timeout=60)
    assert r.returncode == 2
    assert time.monotonic() - t0 < 10.0
    assert address in r.stderr and 'unreachable' in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_bad_spec_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(SPEC.replace('controller.rear_ratio', 'controller.rear_ratoi'))
    r = _sweep(bad, tmp_path / 'sweep')
    assert r.returncode == 2
    assert r.stderr.count('\n') == 1 and "did you mean 'controller.rear_ratio'" in r.stderr
    assert not (tmp_path / 'sweep').exists()


@pytest.mark.slow
def test_a_graph_point_gives_the_headless_row(spec_file, local, tmp_path):
    """--graph: the five-process graph with a bag, evaluated from the bag, in its own domain;
    a point that runs to its end gives the headless run's row byte for byte."""
    one = tmp_path / 'one.yaml'
    one.write_text(SPEC.replace('[-2.0, -0.5]', '[-2.0]').replace('[2.0, 3.0]', '[2.0]'))
    r = _sweep(one, tmp_path / 'sweep', '--graph', '--workers', '1')
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / 'sweep' / 'results.csv').read_text().splitlines()
    assert len(rows) == 2 and ',stable,true,' in rows[1]
    assert rows[1] in (local / 'results.csv').read_text().splitlines()
    point = tmp_path / 'sweep' / 'points' / rows[1].split(',')[0]
    assert (point / 'run' / 'bag' / 'metadata.yaml').is_file()
