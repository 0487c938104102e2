"""Benchmarks of issue 16: ``scripts/bag play`` and the Foxglove live view.

* ``playback``: a recorded bag of ``--duration`` sim seconds played ``--lockstep`` into one
  keep-all subscriber (``ssm_bench.sink``): real-time factor (bag s / wall s, as the player
  reports it), messages the subscriber missed, and whether its bytes are the recorded ones;
  then played paced at ``--rate 1`` and ``--rate 2`` (no subscriber): the wall times and
  their ratio (0.5 is "halves the wall time").
* ``foxglove``: the lockstep graph with and without ``--foxglove PORT`` and one WebSocket
  client subscribed to every channel, run after run in turn (without first in even
  repetitions, with first in odd ones): both real-time factors and their
  ratio, recording (the main job as users run it: the view rides on the recorder's
  subscriptions, ``rtf_ratio``) and with ``--no-record`` (the view a process of its own,
  subscribed to what it serves: ``rtf_ratio_no_record``).
"""
from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from ssm_bench import graph_run

PLAY = [sys.executable, '-m', 'ssm_playback.play']
_PLAYED = re.compile(r'([\d.]+) s of bag time in ([\d.]+) s')


def private_domain(out: Path):
    """A DDS domain of this benchmark's own (``ssm_bringup.domains``: lock file + probe), so
    that the player and its subscriber meet no other graph; ``release()`` it after."""
    from ssm_bringup import domains, graph
    names = [n.name for n in graph.load_graph()] + ['ssm_launcher', 'ssm_bag_player', 'bench_sink']
    return domains.acquire('auto', dict(os.environ), names, {'pid': os.getpid(), 'out': str(out)})


def _play(argv: list[str], timeout: float, env: dict[str, str]) -> tuple[float, float]:
    """(bag seconds, wall seconds) of one ``scripts/bag play``."""
    res = subprocess.run(PLAY + argv + ['--quiet'], capture_output=True, text=True,
                         timeout=timeout, stdin=subprocess.DEVNULL, env=env)
    m = _PLAYED.search(res.stdout)
    if res.returncode != 0 or m is None:
        raise RuntimeError(f'bag play {argv} failed ({res.returncode}): {res.stderr[-500:]}')
    return float(m.group(1)), float(m.group(2))


def record(out: Path, duration: float, seed: int | None) -> Path:
    """A recorded lockstep run of ``duration`` sim seconds (in a domain of its own); its bag."""
    r = graph_run.run_graph(out, duration, seed=seed, extra=['--domain', 'auto'])
    if r['exit_code'] != 0:
        raise RuntimeError(f'recording for the playback bench failed: {r.get("error", "")[-500:]}')
    return out / 'bag'


def playback_figures(bag: Path, duration: float) -> dict[str, float]:
    """The ``playback`` section's figures for ``bag`` (player and sink in a private domain)."""
    lease = private_domain(bag.parent)
    try:
        return _playback_figures(bag, duration, {**os.environ, 'ROS_DOMAIN_ID': str(lease.domain)})
    finally:
        lease.release()


def _playback_figures(bag: Path, duration: float, env: dict[str, str]) -> dict[str, float]:
    sink = subprocess.Popen([sys.executable, '-m', 'ssm_bench.sink', str(bag)],
                            stdout=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL, env=env)
    try:
        assert sink.stdout is not None
        sink.stdout.readline()  # 'ready'
        played, wall = _play([str(bag), '--lockstep', '--wait-for-subscribers', '1'],
                             timeout=120 + 30 * duration, env=env)
        report = json.loads(sink.communicate(timeout=120)[0].strip().splitlines()[-1])
    finally:
        if sink.poll() is None:
            sink.kill()
            sink.communicate()
    _, wall1 = _play([str(bag), '--rate', '1'], timeout=60 + 3 * duration, env=env)
    _, wall2 = _play([str(bag), '--rate', '2'], timeout=60 + 3 * duration, env=env)
    return {'lockstep_rtf': round(played / wall, 3), 'lockstep_wall_s': wall,
            'lockstep_missing': report['expected'] - report['received'],
            'lockstep_bytes_identical': 1 if report['identical'] else 0,
            'rate1_wall_s': wall1, 'rate2_wall_s': wall2, 'rate2_over_rate1': round(wall2 / wall1, 3)}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _client(port: int, stop: threading.Event, counts: list[int]) -> None:
    """A Foxglove WebSocket client subscribed to every channel, reading until ``stop``."""
    from websockets.sync.client import connect
    while not stop.is_set():
        try:
            ws = connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'],
                         max_size=None, open_timeout=2)
            break
        except (OSError, TimeoutError, Exception):  # noqa: BLE001 - not up yet
            time.sleep(0.1)
    else:
        return
    subscribed: set[int] = set()
    with ws:
        while not stop.is_set():
            try:
                msg = ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the server went away at the end of the run
                return
            if isinstance(msg, str):
                doc = json.loads(msg)
                if doc.get('op') == 'advertise':
                    new = [c['id'] for c in doc['channels'] if c['id'] not in subscribed]
                    subscribed.update(new)
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': cid, 'channelId': cid} for cid in new]}))
            else:
                counts[0] += 1


def _viewed_run(out: Path, duration: float, seed: int | None, extra: list[str]) -> tuple[dict, int]:
    """The graph with ``--foxglove`` and one client subscribed to every channel; the
    client's message count."""
    port = _free_port()
    stop, counts = threading.Event(), [0]
    client = threading.Thread(target=_client, args=(port, stop, counts), daemon=True)
    client.start()
    try:
        return graph_run.run_graph(out, duration, seed=seed,
                                   extra=extra + ['--foxglove', str(port)]), counts[0]
    finally:
        stop.set()
        client.join(timeout=5)


def _viewed_pair(out: Path, duration: float, seed: int | None, extra: list[str],
                 viewed_first: bool) -> dict:
    """The graph without and with ``--foxglove`` and a client, in the order given (the bench
    alternates it, so that whatever the first run of a pair leaves behind, page cache or
    a busy core, weighs on both sides alike): RTF, CPU s per sim s of all node processes,
    and the client's messages."""
    if viewed_first:
        viewed, messages = _viewed_run(out / 'viewed', duration, seed, extra)
    plain = graph_run.run_graph(out / 'plain', duration, seed=seed, extra=extra)
    if not viewed_first:
        viewed, messages = _viewed_run(out / 'viewed', duration, seed, extra)
    if plain['exit_code'] or viewed['exit_code']:
        raise RuntimeError(f'foxglove bench runs failed: {plain.get("error")} {viewed.get("error")}')
    without, with_ = plain.get('rtf', 0.0), viewed.get('rtf', 0.0)
    cpu = [round(sum(r['cpu_s'].values()) / duration, 3) for r in (plain, viewed)]
    return {'rtf_without': without, 'rtf_with': with_,
            'rtf_ratio': round(with_ / without, 3) if without else 0.0,
            'cpu_per_sim_s_without': cpu[0], 'cpu_per_sim_s_with': cpu[1],
            'view_cpu_per_sim_s': round(cpu[1] - cpu[0], 3), 'client_messages': messages}


def foxglove_figures(out: Path, duration: float, seed: int | None,
                     repetition: int = 0) -> dict[str, float]:
    """The ``foxglove`` section's figures: lockstep RTF and CPU without and with the live
    view, recording (the plain names) and with ``--no-record`` (``*_no_record``); an odd
    ``repetition`` runs each pair viewed first."""
    first = repetition % 2 == 1
    recording = _viewed_pair(out / 'record', duration, seed, [], first)
    no_record = _viewed_pair(out / 'no-record', duration, seed, ['--no-record'], first)
    return {**recording, **{f'{k}_no_record': v for k, v in no_record.items()}}
