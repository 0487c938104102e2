"""Running a sweep's points on Dask distributed, every finished point saved as it arrives.

* Local (default): an embedded ``distributed.LocalCluster``, one single-threaded worker
  process per core (``workers``). Cluster: ``Client(scheduler)`` on an existing
  ``dask scheduler`` with ``dask worker`` processes; an unreachable address fails within
  ``CONNECT_TIMEOUT_S`` as ``EngineError`` naming it.
* One task per point, keyed by the point's id (``point-<id>``), so Dask never runs a point
  twice at once; the client alone writes ``points/<id>/`` (params.yaml, then metrics.json,
  each written whole and renamed), so a worker killed mid-point loses nothing: the scheduler
  reruns the task on another worker and only the first result is written.
* Ctrl-C (or SIGTERM) cancels what is not finished and keeps everything written;
  ``resume`` skips every point whose metrics.json exists.
"""
from __future__ import annotations

import json
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ssm_sweep.criterion import Stability
from ssm_sweep.address import CONNECT_TIMEOUT_S, probe
from ssm_sweep.errors import EngineError
from ssm_sweep.spec import Point, scenario_yaml

#: longest time between two progress calls while points run [s]
HEARTBEAT_S = 2.0
#: first ROS domain of --graph points, and how many they cycle through (as tests/conftest.py:
#: 30..101 keep clear of 0 and of Fast DDS ports in Linux's ephemeral range)
GRAPH_DOMAIN_FIRST, GRAPH_DOMAINS = 30, 72


def headless_task(resolved: dict[str, Any], stability: Stability) -> dict[str, Any]:
    """A point as a Dask task: ``run_point`` plus which worker ran it."""
    from ssm_sweep.point import run_point
    result = run_point(resolved, stability)
    result['timing']['worker'] = _worker_name()
    return result


def graph_task(resolved: dict[str, Any], stability: Stability, out_dir: str,
               domain_id: int) -> dict[str, Any]:
    """A ``--graph`` point as a Dask task."""
    from ssm_sweep.point import run_graph_point
    result = run_graph_point(resolved, stability, out_dir, domain_id)
    result['timing']['worker'] = _worker_name()
    return result


def _worker_name() -> str:
    try:
        from distributed import get_worker
        return str(get_worker().address)
    except ValueError:
        return 'local'


def write_point(out: Path, point: Point, result: dict[str, Any]) -> None:
    """``points/<id>/params.yaml`` and ``metrics.json`` (last: its presence marks the point done)."""
    d = out / 'points' / point.id
    d.mkdir(parents=True, exist_ok=True)
    _atomic(d / 'params.yaml', scenario_yaml(point.resolved))
    doc = {'id': point.id, 'index': point.index, 'values': point.values, 'seed': point.seed,
           **{k: v for k, v in result.items() if k != 'timing'}}
    _atomic(d / 'timing.json', json.dumps(result.get('timing', {}), sort_keys=True) + '\n')
    _atomic(d / 'metrics.json', json.dumps(doc, indent=1, sort_keys=True, allow_nan=False) + '\n')


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + '.part')
    tmp.write_text(text)
    os.replace(tmp, path)


def is_done(out: Path, point: Point) -> bool:
    return (out / 'points' / point.id / 'metrics.json').is_file()


@dataclass
class EngineInfo:
    """What ran the sweep (for sweep.json)."""

    kind: str                       # 'local' or 'cluster'
    address: str
    workers: list[str] = field(default_factory=list)
    threads: int = 0


@dataclass
class Outcome:
    """How a sweep's run ended."""

    done: int
    failed: int
    interrupted: bool
    wall_s: float                   # first submit to last result [s]
    engine: EngineInfo


def connect(scheduler: str | None, workers: int):
    """A Dask client (and the cluster it owns, or None), ``EngineError`` if unreachable."""
    if scheduler:
        probe(scheduler)   # before importing Dask (seconds on a loaded machine)
    import warnings

    import dask
    from distributed import Client, LocalCluster
    # the scheduler's HTTP server moves to a free port by itself; no need to say so
    warnings.filterwarnings('ignore', message='Port .* is already in use')
    # the worker's statistical profiler samples every thread's stack every 10 ms: CPU
    # taken from the point, and frames (with their buffers) kept alive (issue 18's
    # BufferError); nothing here reads it
    dask.config.set({'distributed.worker.daemon': False,
                     'distributed.worker.profile.enabled': False,
                     'distributed.comm.timeouts.connect': f'{CONNECT_TIMEOUT_S:g}s',
                     'distributed.scheduler.allowed-failures': 3})
    if scheduler:
        try:
            client = Client(scheduler, timeout=f'{CONNECT_TIMEOUT_S:g}s')
        except (OSError, TimeoutError) as exc:
            raise EngineError(f'Dask scheduler {scheduler} is unreachable ({type(exc).__name__}); '
                              f'start it with `dask scheduler` and check the address '
                              f'(tcp://HOST:PORT)') from exc
        if not client.scheduler_info().get('workers'):
            try:
                client.wait_for_workers(1, timeout=30)
            except TimeoutError as exc:
                client.close()
                raise EngineError(f'Dask scheduler {scheduler} has no workers; start some with '
                                  f'`dask worker {scheduler}`') from exc
        client.run(warm_up)
        return client, None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=50)
    client = Client(cluster)
    client.run(warm_up)
    return client, cluster


def warm_up() -> None:
    """Import the point's code on a worker (1-2 s) and load the compiled hot loops
    (``ssm_common.jit``, about 0.5 s) before the first point is timed."""
    import ssm_sweep.point  # noqa: F401
    from ssm_bringup import headless
    headless.load_compiled()


def describe(client, cluster) -> EngineInfo:
    """Kind, address, workers and threads of a connection (for sweep.json)."""
    info = client.scheduler_info()
    return EngineInfo('cluster' if cluster is None else 'local', str(client.scheduler.address),
                      sorted(info.get('workers', {})),
                      sum(w.get('nthreads', 0) for w in info.get('workers', {}).values()))


def run_points(points: list[Point], stability: Stability, out: Path, *, client, cluster,
               graph: bool, on_progress: Callable[[int, int, int], None]) -> Outcome:
    """Run ``points`` (the missing ones) on a connection from ``connect``, write each as it
    finishes; closes the connection (and the cluster it owns) at the end."""
    from distributed import wait
    t0 = time.perf_counter()
    engine = describe(client, cluster)
    done = failed = 0
    interrupted = False
    old_term = signal.signal(signal.SIGTERM, _raise_interrupt)
    # Ctrl-C stops the sweep even when the process was started with SIGINT ignored (as a
    # shell starts background commands of a script): the launcher does the same
    old_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    futures = {}
    try:
        for p in points:
            if graph:
                fut = client.submit(graph_task, p.resolved, stability, str(out / 'points' / p.id),
                                    GRAPH_DOMAIN_FIRST + p.index % GRAPH_DOMAINS,
                                    key=f'graph-point-{p.id}', pure=False)
            else:
                fut = client.submit(headless_task, p.resolved, stability, key=f'point-{p.id}',
                                    pure=False)
            futures[fut] = p
        on_progress(done, failed, len(points))
        pending = set(futures)
        while pending:
            try:
                finished, pending = wait(pending, timeout=HEARTBEAT_S, return_when='FIRST_COMPLETED')
            except TimeoutError:
                on_progress(done, failed, len(points))   # nothing new: the line still moves
                continue
            for fut in sorted(finished, key=lambda f: futures[f].index):
                p = futures[fut]
                try:
                    result = fut.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker and the like: the point failed
                    result = {'status': 'error', 'stable': False,
                              'message': f'{type(exc).__name__}: {exc}'[:500], 'timing': {}}
                write_point(out, p, result)
                done += 1
                failed += result['status'] == 'error'
                on_progress(done, failed, len(points))
        wall = time.perf_counter() - t0
    except KeyboardInterrupt:
        wall = time.perf_counter() - t0
        interrupted = True
        client.cancel(list(futures), force=True)
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, old_int)
        close_connection(client, cluster)
    return Outcome(done, failed, interrupted, wall, engine)


#: how long closing the client, then the embedded cluster, may take each [s]
CLOSE_TIMEOUT_S = 10.0


def close_connection(client, cluster) -> None:
    """Close the client and the cluster it owns. A close that times out or fails (a loaded
    machine, a worker already gone after Ctrl-C) loses nothing, since every finished point is
    on disk by then, so it is said on stderr and the sweep's own outcome stands."""
    import sys
    for what, thing in (('client', client), ('cluster', cluster)):
        if thing is None:
            continue
        try:
            thing.close(timeout=CLOSE_TIMEOUT_S)
        except Exception as exc:  # noqa: BLE001 - distributed's TimeoutError, CommClosedError, ...
            print(f'note: closing the Dask {what} did not finish cleanly ({type(exc).__name__}: '
                  f'{exc}); every finished point is kept', file=sys.stderr, flush=True)


_SIGNAL = [0]


def _raise_interrupt(signum, frame):  # noqa: ARG001 - signal handler signature
    _SIGNAL[0] = signum
    raise KeyboardInterrupt


def interrupt_code() -> int:
    """128 + the signal that stopped the sweep (SIGTERM), or 0 (then SIGINT: 130)."""
    return 128 + _SIGNAL[0] if _SIGNAL[0] else 0
