"""End to end, issue 7 "Hard kill" and "Shared memory": one real recording whose recorder is
SIGKILLed at full rate, in each of its hostings: in the plant's process (the default; the
plant dies with it) and in a process of its own (``--recorder-process own``).

* the launcher stops the rest and exits 1 naming the recorder (and its host);
* the analysis refuses the damaged bag at once with a named error and the repair command;
* ``scripts/bag repair`` makes it readable and reports what was lost, which is at most the
  last second of data (the plant's own log says where it stopped; when it died with the
  recorder, the mocap's count of samples says how far the run got);
* no stale Fast DDS segment (one whose lock nobody holds) is left in /dev/shm by the run.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graph_runner import STOP_LIMIT_S, ensure_stopped, node_pid, start_launcher, wait_for_file_growth
from ssm_bag.reader import open_bag
from ssm_bag.writer import OWN_CHUNK_TYPES
from ssm_common.topics import expected_count, spec_for
from ssm_recorder.core.params import RecorderParams
from ssm_vehicle_sim.core.params import STEP_NS, RosParams, SimParams

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # each test starts the whole graph

SHM = Path('/dev/shm')
NODES = ('vehicle_sim', 'camera', 'controller', 'mocap', 'recorder')


def _locks() -> list[tuple[int, int]]:
    """(pid, inode) of every file lock a live process holds (from /proc/locks: ``N: TYPE
    ADVISORY MODE PID MAJ:MIN:INODE START END``)."""
    out = []
    for line in Path('/proc/locks').read_text().splitlines():
        parts = line.split()
        dev_inode = next((i for i, p in enumerate(parts) if p.count(':') == 2), None)
        if dev_inode is not None and parts[dev_inode - 1].isdigit():
            out.append((int(parts[dev_inode - 1]), int(parts[dev_inode].rsplit(':', 1)[1])))
    return out


def _locked_inodes(pids: set[int] | None = None) -> set[int]:
    """Inodes of files some live process (of ``pids``, if given) holds a lock on."""
    return {ino for pid, ino in _locks() if pids is None or pid in pids}


def _fastdds_lock_files() -> dict[str, int]:
    """Fast DDS shared-memory lock files (``*_el``) in /dev/shm: name -> inode."""
    found = {}
    for p in SHM.glob('fastrtps_*_el'):
        try:
            found[p.name] = p.stat().st_ino
        except FileNotFoundError:
            pass
    return found


def _stale(names) -> list[str]:
    """Of the given lock files, those still present that no live process holds."""
    locked = _locked_inodes()
    now = _fastdds_lock_files()
    return sorted(n for n in names if n in now and now[n] not in locked)


#: the run's processes by hosting: the recorder with the plant, or a process of its own
HOSTINGS = {'plant': ('--recorder-process', 'plant'), 'own': ('--recorder-process', 'own')}
#: how the launcher names the process it saw die
DEAD = {'plant': 'vehicle_sim (with recorder)', 'own': 'recorder'}


@pytest.fixture(scope='module', params=sorted(HOSTINGS))
def killed_run(tmp_path_factory, request):
    out = tmp_path_factory.mktemp(f'hardkill-{request.param}') / 'run'
    proc = start_launcher(['--scenario', 'high_speed', '--duration', '120', '--out', str(out),
                           *HOSTINGS[request.param]])
    try:
        mcap = out / 'bag' / 'bag_0.mcap'
        wait_for_file_growth(mcap, 4_000_000)
        # this run's segments: the lock files its own node processes hold (other graphs on
        # the machine, such as a parallel test run, create and leave segments of their own)
        pids = {node_pid(out, n) for n in NODES}
        locked = _locked_inodes(pids)
        created = {n for n, ino in _fastdds_lock_files().items() if ino in locked}
        os.kill(node_pid(out, 'recorder'), signal.SIGKILL)
        t_kill = time.monotonic()
        _, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - t_kill
    finally:
        ensure_stopped(proc)
    return {'out': out, 'code': proc.returncode, 'stderr': stderr, 'took': took,
            'created': created, 'stale': _stale(created), 'hosting': request.param}


def test_recorder_sigkill_makes_the_launcher_exit_1_naming_it(killed_run):
    assert killed_run['code'] == 1, killed_run['stderr']
    dead = DEAD[killed_run['hosting']]
    assert f'node {dead} ended with exit code {-signal.SIGKILL}' in killed_run['stderr']
    assert killed_run['took'] < STOP_LIMIT_S, killed_run['took']  # budget + margin (graph_runner)


def test_analysis_refuses_the_damaged_bag_naming_the_repair_command(killed_run):
    bag = killed_run['out'] / 'bag'
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, '-m', 'ssm_analysis.cli', str(bag)],
                         capture_output=True, text=True, timeout=60)
    took = time.monotonic() - t0
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    # one line in words, without the exception's class name (issue 12, item 8), saying what
    # is wrong with the file: truncated, no metadata, or no summary
    assert lines[0].startswith('error: ') and not re.match(r'error: \w+Error: ', lines[0]), lines[0]
    assert re.match(r'error: .*(is cut short|has no end magic|has no metadata\.yaml|has no summary)',
                    lines[0]), lines[0]
    assert f'scripts/bag repair {bag}' in lines[0], lines[0]
    assert not (killed_run['out'] / 'metrics.json').exists()  # no silent partial result
    print(f'analysis refused in {took:.2f} s: {lines[0][:120]}')


def _own_chunk_messages(bag, topic: str) -> int:
    """How many messages of ``topic`` one chunk of its own holds (0: it shares the main
    chunks with /clock). The writer flushes every stream's chunk in one write, main stream
    first; the test kills the recorder the moment the file grows, i.e. often during that
    write, and a write cut short by SIGKILL keeps the main chunk and drops the camera's: at
    most one camera chunk (max_chunk_bytes of frames, 64 at 1 MiB) more than the pipeline's
    last few messages, well inside the max_chunk_age bound (0.5 s = 500 frames)."""
    if bag.topics()[topic] not in OWN_CHUNK_TYPES:
        return 0
    size = len(next(d for _, d in bag.read_raw(topic)))
    return -(-RecorderParams().max_chunk_bytes // (size + MCAP_MESSAGE_HEAD))


def _follower_lag_messages(topic: str) -> int:
    """How many messages of ``topic`` its publisher may still owe when the recorder dies, if
    that publisher is a follower (mocap: it answers odometry, and the plant only waits for it
    to be within ``sim.follower_window_steps`` of the plant's step, see ARCHITECTURE.md
    "Time"); 0 for the topics of the lockstep loop itself. The messages of a window: 25 ms of
    mocap are exactly 6 samples."""
    namespaces = {f.rsplit('/', 1)[0] + '/' for f in RosParams().followers}
    if not any(topic.startswith(ns) for ns in namespaces):
        return 0
    window_ns = SimParams().follower_window_steps * STEP_NS
    spec = spec_for(topic)
    return expected_count(spec, 0, window_ns) - 1  # samples in (0, window]: not the one at 0


#: bytes of an MCAP Message record besides its data: opcode, length, channel, sequence, times
MCAP_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8


def test_repair_recovers_all_but_the_last_second_and_reports_the_loss(killed_run):
    out = killed_run['out']
    bag = out / 'bag'
    res = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'repair', str(bag), '--json'],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    report = json.loads(res.stdout)
    assert report['rewritten'] and report['damaged_copy']
    assert report['recovered_bytes'] + report['skipped_bytes'] + report['lost_tail_bytes'] == \
        report['original_bytes']
    b = open_bag(bag)
    counts = b.counts()
    for topic, r in report['topics'].items():
        assert counts[topic] == r['count'], topic
        if r['expected'] is not None:  # the loss reported is exactly what the grid says is gone
            assert r['missing'] == max(0, r['expected'] - r['count']), (topic, r)
            assert r['missing'] <= 5 + _own_chunk_messages(b, topic) + \
                _follower_lag_messages(topic), (topic, r)
            # the recorder's batch executor takes one message of each topic in turn, so at the
            # cut a topic may be a pass (5 ms: 5 steps) past the last /clock, never more
            assert r['count'] - r['expected'] <= 5, (topic, r)

    # the plant's log says where the run was when the launcher stopped it; a plant that died
    # with the recorder says nothing, and the mocap's count of samples (240 Hz from t = 0,
    # within the follower window of the plant's step) says it instead
    plant_log = (out / 'logs' / 'vehicle_sim.log').read_text()
    m = re.search(r'stopped at t = ([0-9.]+) s', plant_log)
    if killed_run['hosting'] == 'plant':
        mocap_log = (out / 'logs' / 'mocap.log').read_text()
        samples = re.search(r'\[mocap\]: (\d+) samples; lost', mocap_log)
        assert samples, mocap_log[-2000:]
        assert m is None, plant_log[-2000:]  # it was killed, it could not say
        plant_end = (int(samples.group(1)) - 1) / 240.0
        last_recovered = report['last_clock_ns'] / 1e9
        lost_s = plant_end - last_recovered
        print(f'recovered up to {last_recovered:.3f} s of the mocap\'s {plant_end:.3f} s: lost '
              f'{lost_s:.3f} s of sim time, {report["lost_tail_bytes"]} B tail; '
              f'{counts["/clock"]} steps kept')
        assert -0.03 <= lost_s <= 1.0  # the mocap may trail the plant by its 25 ms window
    elif m is None:
        # Seen once in about 20 runs, under load: the plant never got to handle the launcher's
        # SIGINT/SIGTERM after its peer's SIGKILL (stuck inside the middleware, see the
        # README's faults section) and the launcher SIGKILLed it within its stop budget. Then
        # there is no position to compare with; the rest of the checks still apply.
        codes = json.loads((out / 'run.json').read_text())['exit_codes']
        assert codes['vehicle_sim'] == -signal.SIGKILL, (codes, plant_log[-2000:])
        print(f'the plant was SIGKILLed by the launcher (no stop position); {counts["/clock"]} '
              f'steps kept')
    else:
        plant_end = float(m.group(1))
        last_recovered = report['last_clock_ns'] / 1e9
        lost_s = plant_end - last_recovered
        print(f'recovered up to {last_recovered:.3f} s of {plant_end:.3f} s: lost {lost_s:.3f} s '
              f'of sim time, {report["lost_tail_bytes"]} B tail; {counts["/clock"]} steps kept')
        assert 0 <= lost_s <= 1.0
    # the repaired bag now passes the stamp-grid check except for the pipeline's tail
    res = subprocess.run([sys.executable, '-m', 'ssm_bag.cli', 'check', str(bag)],
                         capture_output=True, text=True, timeout=60)
    assert 'missing 0 in 0 gaps' in res.stdout, res.stdout


def test_no_stale_shared_memory_segments_are_left(killed_run):
    assert killed_run['created'], 'the run created no Fast DDS segments: transport not SHM?'
    assert killed_run['stale'] == [], (
        f'{len(killed_run["stale"])} stale segments left by the run: {killed_run["stale"]}')
