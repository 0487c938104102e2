"""Benchmarks of the path from command to figures (issue 17), each as a side-by-side ratio.

* ``record``: the lockstep graph with recording and with ``--no-record``, back to back in one
  repetition: ``rtf_ratio`` (RTF with / without), CPU per sim second of both, bag size per
  sim second;
* ``record_cost``: where recording's cost goes (diagnostic, no target): the graph recording
  everything, nothing (``--no-record``), everything but the camera frames, and only what the
  plant hands to the recorder in its process; each recording's cost as wall time per sim
  second beyond ``--no-record``, the shares of the three groups, and the ratio the CPU alone
  predicts (``record_cost_figures``);
* ``analysis``: the whole ``scripts/analyze BAG`` (environment check and Python) of this
  checkout and of git ``--ref`` (the code before issue 17, exported with ``git archive``, run
  under this checkout's environment set-up) on the same bag, in turn: ``wall_s``, ``cpu_s``,
  ``ref_wall_s``, ``ref_cpu_s``, ``speedup_wall``, ``speedup_cpu``, ``wall_per_sim_s``,
  ``metrics_differ`` (0 when the two metrics.json are the same bytes), ``speedup_data_cpu``
  of the data path alone (``load_run`` + ``metrics.compute``, no figures: ``data_cpu_s``,
  ``ref_data_cpu_s``), and in-process ``load_cpu_s`` (``load_run``) against
  ``read_floor_cpu_s``, the physical limit: reading (``os.pread``) and decompressing exactly
  the chunks and message indexes that ``load_run`` needs;
* ``e2e``: ``./scripts/run`` of the scenario (3 laps, with analysis), from command to printed
  summary: ``e2e_wall_s`` against the plant's stepping wall time, split into start-up and stop
  (``graph_wall_s - stepping_wall_s``) and analysis plus launcher (``e2e_wall_s -
  graph_wall_s``); ``e2e_excess_s`` = ``e2e_wall_s - 1.3 x stepping_wall_s``.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

from ssm_bench import graph_run as bench_graph

#: the commit before issue 17 (main, 2026-12-17): "today" of the analysis speed-up
REF_BEFORE_ISSUE_17 = 'b4ffca8'
ANALYSED = ('/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
            '/ssm/controller/log', '/ssm/mocap/markers')
REPO = Path(__file__).resolve().parents[4]


def runs_in_turn(out: Path, duration: float, flags: dict[str, list[str]], flip: bool,
                 launch: dict) -> dict[str, dict] | None:
    """Run the graph once per entry of ``flags`` (name -> extra launcher arguments), back to
    back into ``out/NAME``: in ``flags``' order, or the reverse with ``flip`` (the bench
    alternates, so a host that slows down favours none). Returns name -> ``run_graph``'s
    result, or None when one of them failed or reported no RTF."""
    order = list(flags)[::-1] if flip else list(flags)
    done = {name: bench_graph.run_graph(out / name, duration, **{
        **launch, 'extra': list(launch.get('extra') or []) + flags[name]}) for name in order}
    if any(r['exit_code'] or not r.get('rtf') for r in done.values()):
        return None
    return done


def record_figures(out: Path, duration: float, flip: bool = False,
                   **launch) -> dict[str, float] | None:
    """One repetition of ``record``: the graph recording (the recorder in the plant's
    process, the default), without recording, and recording with the recorder in a process
    of its own (``--recorder-process own``), back to back: in that order, or the reverse
    with ``flip`` (the bench alternates, so a host that slows down favours neither)."""
    done = runs_in_turn(out, duration, {'record': [], 'no_record': ['--no-record'],
                                        'record_own': ['--recorder-process', 'own']},
                        flip, launch)
    if done is None:
        return None
    rec, bare, own = done['record'], done['no_record'], done['record_own']
    a, b, c = (bench_graph.graph_figures(r) for r in (rec, bare, own))
    mcap = next((out / 'record' / 'bag').glob('*.mcap'))
    sim_s = rec.get('sim_s') or duration
    return {'rtf_record': a['rtf'], 'rtf_no_record': b['rtf'], 'rtf_ratio': a['rtf'] / b['rtf'],
            'cpu_per_sim_s_record': a.get('cpu_per_sim_s'),
            'cpu_per_sim_s_no_record': b.get('cpu_per_sim_s'),
            # the plant's process with the recorder against the plant alone
            'recorder_cpu_per_sim_s': ((a.get('cpu_s.vehicle_sim+recorder') or 0.0)
                                       - (b.get('cpu_s.vehicle_sim') or 0.0)) / sim_s,
            'rtf_record_own': c['rtf'], 'rtf_ratio_own': c['rtf'] / b['rtf'],
            'cpu_per_sim_s_record_own': c.get('cpu_per_sim_s'),
            'recorder_cpu_per_sim_s_own': (c.get('cpu_s.recorder') or 0.0) / sim_s,
            'bag_mb_per_sim_s': mcap.stat().st_size / 1e6 / sim_s}


#: ``record_cost``'s recordings, in the order one repetition runs them (``record_cost_figures``)
COST_RECORDINGS = ('record', 'no_record', 'no_image', 'plant_only')


def cost_topics() -> dict[str, tuple[str, ...]]:
    """The topics of ``no_image`` (the recorder's default topics but the image streams,
    those the bag writes in chunks of their own) and of ``plant_only`` (the default topics
    the plant hands over in its process, ``LOCAL_TOPICS``)."""
    from ssm_bag.writer import OWN_CHUNK_TYPES
    from ssm_common.topics import DEFAULT_TOPICS, spec_for
    from ssm_vehicle_sim.node import LOCAL_TOPICS
    return {'no_image': tuple(t for t in DEFAULT_TOPICS
                              if spec_for(t).msgtype not in OWN_CHUNK_TYPES),
            'plant_only': tuple(t for t in DEFAULT_TOPICS if t in LOCAL_TOPICS)}


def _topics_arg(topics: tuple[str, ...]) -> list[str]:
    return ['--param', 'recorder.topics=[' + ','.join(topics) + ']']


def record_cost_figures(out: Path, duration: float, flip: bool = False,
                        **launch) -> dict[str, float] | None:
    """One repetition of ``record_cost``: four lockstep runs back to back (reversed with
    ``flip``): recording the default topics, ``--no-record``, the default topics but the
    camera frames (``no_image``), and only the plant's four 1 kHz outputs and the commands it
    receives (``plant_only``, all handed over in the plant's process, no DDS reader at all).

    Figures: ``rtf_*`` of each; ``cost_s_per_sim_s_*``, the wall time [s] each recording
    adds per sim second (``1/rtf - 1/rtf_no_record``, of this repetition); ``rtf_ratio`` and
    ``rtf_ratio_no_image`` against ``--no-record``; ``cpu_ratio``, the graph's CPU per sim
    second without recording over with it: the RTF ratio a graph bound by its CPU would
    show; ``recording_cpu_per_sim_s``, the CPU seconds recording adds, and where
    (``recording_cpu_split``). The shares of the three groups come from the medians of the
    costs (``record_cost_shares``).
    """
    flags = {'record': [], 'no_record': ['--no-record'],
             **{name: _topics_arg(topics) for name, topics in cost_topics().items()}}
    done = runs_in_turn(out, duration, {name: flags[name] for name in COST_RECORDINGS}, flip,
                        {**launch, 'threads': True})  # for recording_cpu_split
    if done is None:
        return None
    rtf = {name: r['rtf'] for name, r in done.items()}
    cpu = {name: bench_graph.graph_figures(r).get('cpu_per_sim_s') or 0.0
           for name, r in done.items()}
    cost = {name: 1.0 / rtf[name] - 1.0 / rtf['no_record'] for name in rtf}
    fig = {f'rtf_{name}': rtf[name] for name in COST_RECORDINGS}
    fig.update({f'cost_s_per_sim_s_{name}': cost[name] for name in ('record', 'no_image',
                                                                       'plant_only')})
    fig.update({'rtf_ratio': rtf['record'] / rtf['no_record'],
                'rtf_ratio_no_image': rtf['no_image'] / rtf['no_record'],
                'cpu_ratio': cpu['no_record'] / cpu['record'] if cpu['record'] else 0.0,
                'recording_cpu_per_sim_s': cpu['record'] - cpu['no_record']})
    fig.update(recording_cpu_split(done['record'], done['no_record']))
    return fig


#: where ``record_cost`` reports recording's CPU: the plant's process (which hosts the
#: recorder) by thread kind (``graph_run.thread_kind``), and every other process together
CPU_SPLIT = ('plant_main', 'plant_dds', 'plant_bag_flush', 'plant_other', 'other_processes')


def recording_cpu_split(record: dict, no_record: dict) -> dict[str, float]:
    """CPU seconds per sim second that recording adds, by where they are spent: the
    ``recording_cpu_`` + ``CPU_SPLIT`` figures, each ``record`` minus ``no_record``
    (``run_graph`` results). The plant's process is the node name starting with
    ``vehicle_sim`` (``vehicle_sim+recorder`` when it hosts the recorder)."""
    def split(r: dict) -> dict[str, float]:
        sim = r.get('sim_s') or 0.0
        if not sim:
            return {}
        out = dict.fromkeys(CPU_SPLIT, 0.0)
        for name, kinds in r.get('cpu_threads_s', {}).items():
            if name.startswith('vehicle_sim'):
                for kind, c in kinds.items():
                    out[f'plant_{kind}'] += c / sim
            else:
                out['other_processes'] += sum(kinds.values()) / sim
        return out
    a, b = split(record), split(no_record)
    if not a or not b:
        return {}
    return {f'recording_cpu_{k}': a[k] - b[k] for k in CPU_SPLIT}


def record_cost_shares(figures: dict[str, dict]) -> dict[str, dict]:
    """The shares of recording's cost, from the summarised ``record_cost`` figures.

    Each share is a difference of two costs, each a difference of two noisy RTFs, so it is
    taken from the medians over the repetitions rather than per repetition (where one slow
    run can make a share negative): ``share_plant_topics`` = plant_only / record,
    ``share_images`` = (record - no_image) / record, ``share_other`` = (no_image -
    plant_only) / record, each as a summary with min = max = median. Empty when recording
    cost nothing measurable (a median cost <= 0).
    """
    med = {name: figures[f'cost_s_per_sim_s_{name}']['median']
           for name in ('record', 'no_image', 'plant_only')}
    full = med['record']
    if full <= 0:
        return {}
    n = figures['cost_s_per_sim_s_record']['n']
    shares = {'share_plant_topics': med['plant_only'] / full,
              'share_images': (full - med['no_image']) / full,
              'share_other': (med['no_image'] - med['plant_only']) / full}
    return {k: {'median': v, 'min': v, 'max': v, 'n': n} for k, v in shares.items()}


def export_ref(ref: str, into: Path) -> Path:
    """``git archive REF ros2_ws/src`` unpacked into ``into``; returns its ``ros2_ws/src``."""
    data = subprocess.run(['git', '-C', str(REPO), 'archive', ref, 'ros2_ws/src'],
                          capture_output=True, check=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(into, filter='data')
    return into / 'ros2_ws' / 'src'


#: CPU seconds of the data path alone (bag -> metrics, no figures), printed by a child
_DATA_PATH = (
    'import sys, time\n'
    'from ssm_analysis import metrics\n'
    'from ssm_analysis.run import load_run\n'
    't = time.process_time()\n'
    'metrics.compute(load_run(sys.argv[1]))\n'
    'print(time.process_time() - t)\n')


def _timed(argv: list[str], env: dict[str, str]) -> tuple[float, float, int]:
    """(wall s, CPU s of the child, exit code) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    code = subprocess.call(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, code


def read_floor_cpu_s(bag_dir: Path, topics=ANALYSED) -> float:
    """CPU seconds to pread and decompress the chunks holding ``topics`` and every message
    index (what ``load_run`` cannot do without), nothing else."""
    import ssm_bag
    from ssm_bag.index_read import IndexedFile
    b = ssm_bag.open_bag(bag_dir)
    cids = {cid for t, cid in b._cids.items() if t in topics}  # noqa: SLF001
    t0 = time.process_time()
    with IndexedFile(b.mcap_path, b.summary) as f:
        fd = f._file.fileno()  # noqa: SLF001
        for chunk in f._chunks:  # noqa: SLF001
            os.pread(fd, chunk.chunk_length + chunk.message_index_length,
                     chunk.chunk_start_offset)
            if cids & set(chunk.message_index_offsets):
                f.records(chunk)
    return time.process_time() - t0


#: ``scripts/analyze`` of the ``--ref`` export: the same environment set-up as this checkout's
#: (``scripts/lib/bootstrap.sh``; the ref's own would rebuild .venv for its requirements),
#: then the ref's packages first on PYTHONPATH. Arguments: bootstrap.sh, the ref's package
#: directories, then the analysis' own arguments.
_REF_ANALYZE = ('source "$1" >/dev/null && PYTHONPATH="$2${PYTHONPATH:+:$PYTHONPATH}" '
                'exec python -m ssm_analysis.cli "${@:3}"')


def analysis_figures(bag_dir: Path, out: Path, src_ref: Path | None) -> dict[str, float]:
    """One repetition of ``analysis`` on ``bag_dir`` (see the module docstring); without
    ``src_ref`` (the reference could not be exported) only this checkout's figures.

    ``wall_s`` / ``cpu_s`` are the whole command, ``scripts/analyze BAG --out DIR`` (bash,
    the environment check of ``scripts/lib/bootstrap.sh``, Python), and ``ref_wall_s`` /
    ``ref_cpu_s`` the same command with the ref's code (``_REF_ANALYZE``)."""
    import ssm_bag
    from ssm_analysis.run import load_run
    env = dict(os.environ)
    data = [sys.executable, '-c', _DATA_PATH, str(bag_dir)]
    fig: dict[str, float] = {}
    if src_ref is not None:
        ref_env = dict(env)
        ref_path = os.pathsep.join(str(p) for p in sorted(src_ref.iterdir()) if p.is_dir())
        ref_env['PYTHONPATH'] = os.pathsep.join([ref_path, env.get('PYTHONPATH', '')])
        ref_cmd = ['bash', '-c', _REF_ANALYZE, 'ref-analyze',
                   str(REPO / 'scripts' / 'lib' / 'bootstrap.sh'), ref_path,
                   str(bag_dir), '--out', str(out / 'ref')]
        ref_wall, ref_cpu, ref_code = _timed(ref_cmd, env)
        if ref_code:
            raise RuntimeError(f'analysis of the reference failed (exit {ref_code}) on {bag_dir}')
        fig.update(ref_wall_s=ref_wall, ref_cpu_s=ref_cpu, ref_data_cpu_s=float(subprocess.run(
            data, env=ref_env, capture_output=True, text=True, check=True).stdout))
    wall, cpu, code = _timed([str(REPO / 'scripts' / 'analyze'), str(bag_dir), '--out',
                              str(out / 'new')], env)
    if code:
        raise RuntimeError(f'analysis failed (exit {code}) on {bag_dir}')
    new_data = float(subprocess.run(data, env=env, capture_output=True, text=True,
                                    check=True).stdout)
    t0 = time.process_time()
    load_run(bag_dir)
    load_cpu = time.process_time() - t0
    clock = ssm_bag.open_bag(bag_dir).log_times(['/clock'])['/clock']
    sim_s = max(float(clock[-1]) * 1e-9, 1e-3)
    fig.update(wall_s=wall, cpu_s=cpu, wall_per_sim_s=wall / sim_s, data_cpu_s=new_data,
               load_cpu_s=load_cpu, read_floor_cpu_s=read_floor_cpu_s(bag_dir))
    if src_ref is not None:
        differ, added = metrics_against_ref(out / 'ref' / 'metrics.json', out / 'new' / 'metrics.json')
        fig.update(speedup_wall=fig['ref_wall_s'] / wall, speedup_cpu=fig['ref_cpu_s'] / cpu,
                   speedup_data_cpu=fig['ref_data_cpu_s'] / new_data,
                   metrics_differ=int(differ), metrics_added_keys=added)
    return fig


def metrics_against_ref(ref: Path, new: Path) -> tuple[bool, int]:
    """Whether the new metrics.json differs from the ref's in anything the ref reported, and
    how many top-level entries the new one adds (later issues added e.g. ``course``): the
    shared entries are compared as the JSON text the analysis writes, byte for byte."""
    a, b = json.loads(ref.read_text()), json.loads(new.read_text())
    common = {k: b[k] for k in b if k in a}
    return json.dumps(a, indent=1) != json.dumps(common, indent=1), len(set(b) - set(a))


def e2e_figures(out: Path, scenario: str, seed: int, extra: list[str],
                duration: float | None = None) -> dict[str, float] | None:
    """One ``./scripts/run`` with analysis, of the scenario's own length (or ``duration``)."""
    argv = [sys.executable, '-m', 'ssm_bringup.launcher', '--quiet', '--scenario', scenario,
            '--seed', str(seed), '--out', str(out)] + list(extra)
    if duration is not None:
        argv += ['--duration', str(duration)]
    t0 = time.monotonic()
    code = subprocess.call(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    total = time.monotonic() - t0
    if code:
        return None
    import json
    run = json.loads((out / 'run.json').read_text())
    stepping = run['plant']['wall_s']
    graph = run['wall_time_s']
    return {'e2e_wall_s': total, 'stepping_wall_s': stepping, 'graph_wall_s': graph,
            'startup_and_stop_s': graph - stepping, 'analysis_and_launcher_s': total - graph,
            'e2e_excess_s': total - 1.3 * stepping}


def ref_tree(ref: str) -> tuple[tempfile.TemporaryDirectory, Path | None, str]:
    """A temporary export of ``ref`` (keep the first item alive while it is used), or None
    and the reason (no git, a shallow clone without that commit)."""
    tmp = tempfile.TemporaryDirectory(prefix='ssm-bench-ref-')
    try:
        return tmp, export_ref(ref, Path(tmp.name)), ''
    except (OSError, subprocess.CalledProcessError, tarfile.TarError) as exc:
        err = getattr(exc, 'stderr', b'') or b''
        return tmp, None, f'cannot export {ref}: {err.decode(errors="replace").strip() or exc}'

