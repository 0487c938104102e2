"""Bench of the whole graph: one ``./scripts/run`` (the launcher, as a subprocess) measured.

Per run: the plant's own figures (its ``run stats:`` JSON log line: sim time, wall time from
"graph ready" to the last step, late steps, lag), CPU seconds of every node process (sampled
from ``/proc/<pid>/stat`` while it runs) and of its threads by kind (``/proc/<pid>/task``),
and the recording report (messages per topic
against the expected count).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from ssm_bag.writer import REPORT_NAME
from ssm_bringup.processes import plant_stats

ONE_KHZ = ('/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
           '/ssm/camera/image_raw', '/ssm/controller/command')
_TICKS = os.sysconf('SC_CLK_TCK')


def _children(ppid: int) -> dict[int, str]:
    """pid -> node name of the launcher's node processes (``__node:=NAME`` in argv)."""
    found = {}
    for entry in os.scandir('/proc'):
        if not entry.name.isdigit():
            continue
        try:
            with open(f'/proc/{entry.name}/stat', 'rb') as fh:
                stat = fh.read()
            if int(stat[stat.rindex(b')') + 2:].split()[1]) != ppid:
                continue
            argv = Path(f'/proc/{entry.name}/cmdline').read_bytes().split(b'\0')
        except (OSError, ValueError):
            continue
        name = next((a.decode()[8:] for a in argv if a.startswith(b'__node:=')), None)
        if name is None and b'ssm_bringup.compose' in argv:
            # ./scripts/run --compose: every node in one process ('graph'); recording, the
            # plant's process with the recorder ('vehicle_sim+recorder', '+view' with
            # --foxglove); --recorder-process own --foxglove: 'recorder+view'
            nodes = argv[argv.index(b'--nodes') + 1].decode().split(',') if b'--nodes' in argv else []
            name = 'graph' if not nodes or {'vehicle_sim', 'camera'} <= set(nodes) else '+'.join(nodes)
        if name:  # other children (fastdds shm clean, the analysis) are not nodes
            found[int(entry.name)] = name
    return found


def thread_kind(comm: str, main: bool) -> str:
    """The group a thread's CPU is reported in: ``main`` (the process's Python and, with
    rclpy's executors, its callbacks), ``dds`` (Fast DDS's own threads: receive, events,
    discovery), ``bag_flush`` (``ssm_bag.flush_thread``: chunk compression and writes),
    ``other`` (anything else)."""
    if main:
        return 'main'
    if comm.startswith('dds.'):
        return 'dds'
    if comm.startswith('flush '):
        return 'bag_flush'
    return 'other'


def _thread_cpu_s(pid: int) -> dict[str, tuple[str, float]]:
    """tid -> (``thread_kind``, utime + stime [s]) of a process's live threads."""
    found: dict[str, tuple[str, float]] = {}
    try:
        tids = os.listdir(f'/proc/{pid}/task')
    except OSError:
        return found
    for tid in tids:
        try:
            with open(f'/proc/{pid}/task/{tid}/stat', 'rb') as fh:
                stat = fh.read()
        except OSError:
            continue  # ended meanwhile
        comm = stat[stat.index(b'(') + 1:stat.rindex(b')')].decode(errors='replace')
        found[tid] = (thread_kind(comm, tid == str(pid)), _stat_cpu_s(stat))
    return found


def by_kind(threads: dict[str, tuple[str, float]]) -> dict[str, float]:
    """CPU seconds per thread kind of ``_thread_cpu_s``-style samples."""
    kinds: dict[str, float] = {}
    for kind, c in threads.values():
        kinds[kind] = kinds.get(kind, 0.0) + c
    return kinds


def _stat_cpu_s(stat: bytes) -> float:
    """utime + stime [s] of a ``/proc/.../stat`` line (a process's or a thread's)."""
    fields = stat[stat.rindex(b')') + 2:].split()
    return (int(fields[11]) + int(fields[12])) / _TICKS


def _cpu_s(pid: int) -> float | None:
    """utime + stime [s] of a process (None once it is gone)."""
    try:
        with open(f'/proc/{pid}/stat', 'rb') as fh:
            return _stat_cpu_s(fh.read())
    except OSError:
        return None


def run_graph(out: Path, duration: float, *, scenario: str = 'high_speed', realtime: bool = False,
              compose: bool = False, seed: int | None = 1, extra: list[str] | None = None,
              timeout: float | None = None, env: dict[str, str] | None = None,
              threads: bool = False) -> dict:
    """Run the launcher once (recording, no analysis); return its figures.

    Keys: ``exit_code``, ``launcher_wall_s`` (whole command incl. start-up), the plant stats
    (``sim_s``, ``wall_s``, ``rtf``, ``late_steps``, ``steps_over_2ms``, ``worst_lag_ms``),
    ``cpu_s`` per node, with ``threads`` also ``cpu_threads_s`` per node and
    ``thread_kind`` (each thread at its last sample, at most 0.1 s before it ended; off by
    default, since reading every thread's stat 10 times a second takes CPU from the graph
    being measured), ``counts`` and ``expected`` per 1 kHz topic, ``missing_frames``.
    """
    argv = [sys.executable, '-m', 'ssm_bringup.launcher', '--quiet', '--no-analysis',
            '--scenario', scenario, '--duration', str(duration), '--out', str(out)]
    if seed is not None:
        argv += ['--seed', str(seed)]
    if realtime:
        argv.append('--realtime')
    if compose:
        argv.append('--compose')
    argv += extra or []
    t0 = time.monotonic()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, env={**os.environ, **(env or {})})
    cpu: dict[str, float] = {}
    by_thread: dict[str, dict[str, tuple[str, float]]] = {}  # node -> tid -> last sample
    pids: dict[int, str] = {}
    deadline = t0 + (timeout or 120.0 + 30.0 * duration)
    while proc.poll() is None:
        if time.monotonic() > deadline:
            proc.terminate()
            break
        pids.update(_children(proc.pid))
        for pid, name in pids.items():
            c = _cpu_s(pid)
            if c is not None:
                cpu[name] = c
                if threads:  # a thread's last sample stays after it ends (DDS's do first)
                    by_thread.setdefault(name, {}).update(_thread_cpu_s(pid))
        time.sleep(0.1)
    stdout, stderr = proc.communicate(timeout=60)
    wall = time.monotonic() - t0
    result: dict = {'exit_code': proc.returncode, 'launcher_wall_s': round(wall, 3),
                    'cpu_s': {k: round(v, 2) for k, v in sorted(cpu.items())},
                    'argv': argv[1:]}
    if threads:
        result['cpu_threads_s'] = {name: {kind: round(c, 2) for kind, c in
                                          sorted(by_kind(tids).items())}
                                   for name, tids in sorted(by_thread.items())}
    if proc.returncode != 0:
        result['error'] = (stderr or b'').decode(errors='replace')[-2000:]
    stats = plant_stats(out / 'logs' / 'vehicle_sim.log')
    if stats is None and compose:
        stats = plant_stats(out / 'logs' / 'graph.log')
    result.update(stats or {})
    report_path = out / 'bag' / REPORT_NAME
    if report_path.exists():
        report = json.loads(report_path.read_text())
        topics = report['topics']
        expected = int(round(duration * 1000))
        result['counts'] = {t: topics[t]['count'] for t in ONE_KHZ if t in topics}
        result['expected'] = expected
        result['missing'] = {t: expected - topics[t]['count'] for t in ONE_KHZ if t in topics}
        result['missing_frames'] = expected - topics.get('/ssm/camera/image_raw', {}).get('count', 0)
        result['messages'] = report['messages']
    return result


def graph_figures(r: dict) -> dict[str, float]:
    """Flat figures of a lockstep run for the bench table."""
    fig = {'rtf': r.get('rtf', 0.0), 'wall_s': r.get('wall_s', 0.0),
           'launcher_wall_s': r['launcher_wall_s'],
           'frames_missing': r.get('missing_frames', -1),
           'messages_missing': sum(r.get('missing', {}).values()) if 'missing' in r else -1}
    for name, c in r['cpu_s'].items():
        fig[f'cpu_s.{name}'] = c
    fig['cpu_s.total'] = round(sum(r['cpu_s'].values()), 2)
    sim = r.get('sim_s') or 0.0
    # CPU seconds the graph needs per sim second: with P cores, RTF <= P / this
    fig['cpu_per_sim_s'] = round(fig['cpu_s.total'] / sim, 3) if sim else -1.0
    return fig


def realtime_figures(r: dict) -> dict[str, float]:
    """Flat figures of a realtime run: camera rate, late/lost frames, lag."""
    steps = r.get('steps', 0) or 1
    wall = r.get('stepping_wall_s') or r.get('wall_s', 0.0)
    frames = r.get('counts', {}).get('/ssm/camera/image_raw', 0)
    return {'camera_rate_hz': round(frames / wall, 2) if wall > 0 else 0.0,
            'late_frames': r.get('late_steps', -1),
            'lost_frames': r.get('missing_frames', -1),
            'messages_missing': sum(r.get('missing', {}).values()) if 'missing' in r else -1,
            'worst_lag_ms': r.get('worst_lag_ms', -1.0),
            'share_steps_over_2ms_pct': round(100.0 * r.get('steps_over_2ms', 0) / steps, 3),
            'cpu_s.total': round(sum(r['cpu_s'].values()), 2)}
