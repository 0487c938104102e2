"""./scripts/run: start the whole graph, record, analyse, summarise.

    ./scripts/run                          # high_speed, 3 laps, lockstep, recorded + analysed
    ./scripts/run --scenario low_speed --duration 5 --seed 3 --out runs/low
    ./scripts/run --param controller.kp=0.6 --realtime

Exit codes: 0 complete, 1 a node failed (named, with its last lines), 2 bad input (nothing
started), 130 / 143 stopped by SIGINT / SIGTERM (the bag is closed and complete up to then).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any

from ssm_bringup import course_checks, domains, live_view, run_report
from ssm_bringup import scenario as scn
from ssm_bringup.processes import Graph, NodeProcess, node_argv, plant_stats
from ssm_bringup import graph as graph_desc

EXIT_OK, EXIT_NODE_FAILED, EXIT_BAD_INPUT = 0, 1, 2
MIN_FREE_BYTES = 200 * 1024 * 1024
SEED_MAX = 2 ** 31 - 1  # the nodes' seed parameters' range


EXIT_CODES_HELP = """exit codes:
  0        the run is complete
  1        a node failed (the launcher names it and prints its last lines), or the analysis
           found more messages in the bag than the run produced
  2        bad input: one line names the problem and the allowed values; nothing started
  130/143  stopped by SIGINT/SIGTERM: the bag is closed and complete up to then"""


class LaunchError(Exception):
    """Bad input to the launcher: printed as one line, exit code 2, nothing started."""


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='scripts/run', description=__doc__.split('\n\n')[0],
                                 epilog=EXIT_CODES_HELP,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--scenario', default='high_speed',
                    help='bundled scenario name or path to a .yaml parameter file (default high_speed)')
    length = ap.add_mutually_exclusive_group()
    length.add_argument('--duration', type=float, help='sim time to run [s]')
    length.add_argument('--laps', type=int, help='laps of the front axle to run')
    ap.add_argument('--seed', type=int, help='seed of every random source (camera noise, mocap noise and occlusion)')
    ap.add_argument('--realtime', action='store_true',
                    help='wall-clock paced instead of lockstep; the camera and controller then keep '
                         'only the newest input (camera.input_depth, controller.inputs.depth = 1, '
                         'controller.inputs.sync = latest), as a robot\'s pipeline does')
    ap.add_argument('--realtime-factor', type=float, metavar='F',
                    help='realtime at F sim seconds per wall second (0.5 = half speed, so a slow '
                         'machine can keep up); implies --realtime')
    ap.add_argument('--out', help='output folder (default runs/<timestamp>/)')
    ap.add_argument('--no-record', action='store_true', help='do not record a bag (no analysis)')
    ap.add_argument('--no-analysis', action='store_true', help='record but do not analyse')
    ap.add_argument('--param', action='append', default=[], metavar='NODE.NAME=VALUE',
                    help='parameter override, repeatable (e.g. controller.kp=0.8)')
    ap.add_argument('--list-scenarios', action='store_true', help='print the bundled scenarios and exit')
    ap.add_argument('--quiet', action='store_true', help='no progress line')
    ap.add_argument('--domain', default='auto', metavar='auto|env|N',
                    help='ROS_DOMAIN_ID of the run: auto (default) takes the caller\'s domain when '
                         'no other ssm-sim graph is on it, else a free one, and prints it; N takes '
                         'domain N or refuses when it is busy; env takes the caller\'s without a check')
    ap.add_argument('--foxglove', nargs='?', type=int, const=8765, metavar='PORT',
                    help='also serve the topics to Foxglove on ws://127.0.0.1:PORT (default '
                         '8765; the view node of ssm_view, not a follower: it never holds the run '
                         'back. Recording, it runs beside the recorder on the recorder\'s '
                         'messages (in the plant\'s process: OUT/logs/vehicle_sim.log, or with '
                         '--recorder-process own OUT/logs/recorder.log); with --no-record it is a '
                         'process of its own (OUT/logs/view.log))')
    ap.add_argument('--recorder-process', choices=('plant', 'own'), default='plant',
                    help='where the recorder runs: plant (default): in the plant\'s process, '
                         'recording the plant\'s outputs and the command from the plant\'s own '
                         'hands (no fifth DDS reader of them; log in OUT/logs/vehicle_sim.log); own: '
                         'a process of its own on DDS subscriptions only, as for a real robot '
                         '(OUT/logs/recorder.log)')
    ap.add_argument('--compose', action='store_true',
                    help='run every node in one process (separate nodes, one executor): faster, '
                         'less isolated; logs in OUT/logs/graph.log')
    return ap.parse_args(argv)


#: what --realtime sets unless --param says otherwise: inputs keep only the newest message
REALTIME_INPUTS = (('camera', 'input_depth', 1), ('controller', 'inputs.depth', 1),
                   ('controller', 'inputs.sync', 'latest'))


def build_plan(args: argparse.Namespace) -> dict[str, Any]:
    """Validate everything and decide what to start. Raises LaunchError on bad input."""
    if args.seed is not None and not 0 <= args.seed <= SEED_MAX:
        raise LaunchError(f'--seed {args.seed}: expected an integer 0..{SEED_MAX} (it seeds the '
                          f'camera noise and the mocap noise and occlusion)')
    try:
        live_view.check_port(getattr(args, 'foxglove', None))
    except live_view.PortError as exc:
        raise LaunchError(str(exc)) from exc
    try:
        domains.parse_mode(args.domain)  # a bad --domain is refused before anything is made
        domains.caller_domain(dict(os.environ))
    except domains.DomainError as exc:
        raise LaunchError(str(exc)) from exc
    try:
        nodes = graph_desc.select(graph_desc.load_graph(), [] if args.no_record else ['record'])
        path = scn.resolve(args.scenario)
        scenario = scn.load(path)
        shared = scn.shared_facts(nodes)
        overrides = scn.run_overrides(nodes, args.param, duration=args.duration, laps=args.laps,
                                      seed=args.seed)
        plant = overrides[graph_desc.PLANT]
        if args.realtime_factor is not None:
            args.realtime = True
            plant['sim.realtime_factor'] = args.realtime_factor
        if args.realtime:
            plant['sim.clock_mode'] = 'realtime'
            for node, name, value in REALTIME_INPUTS:
                overrides[node].setdefault(name, value)
        plant.update(graph_desc.plant_wiring(nodes))
        resolved = scn.check(scenario, nodes, overrides, scn.node_defaults(nodes))
        course_checks.check_steering(resolved)
    except (scn.ScenarioError, graph_desc.GraphError, course_checks.CourseCheckError) as exc:
        raise LaunchError(str(exc)) from exc
    warning = course_checks.volume_warning(resolved)
    if warning:
        print(warning, file=sys.stderr)
    if 'recorder' in resolved:  # the facts the analysis needs travel in the bag
        custom = recorded_facts(resolved)
        overrides['recorder']['custom_data'] = custom
        resolved['recorder'] = dataclasses.replace(resolved['recorder'], custom_data=custom)
    sim = resolved[graph_desc.PLANT].sim
    if not args.no_record and sim.duration <= 0 and sim.laps <= 0:
        zero = ' (--duration 0 and --laps 0 mean "no end")' if (
            args.duration == 0 or args.laps == 0) else ' (or set sim.duration / sim.laps in the scenario)'
        raise LaunchError(f'a recorded run needs an end: give --duration SECONDS > 0 or --laps N > 0{zero}')
    return {'nodes': nodes, 'scenario': scenario, 'overrides': overrides, 'resolved': resolved,
            'shared': shared}


def prepare_out(args: argparse.Namespace) -> Path:
    """Create the output folder and check it is writable with room to spare."""
    out = Path(args.out) if args.out else Path('runs') / datetime.now().strftime('%Y%m%d-%H%M%S')
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / 'logs').mkdir(exist_ok=True)
        probe = out / '.write-test'
        probe.write_bytes(b'ok')
        probe.unlink()
    except OSError as exc:
        raise LaunchError(f'output folder {out} is not writable: {exc.strerror}; choose another with --out')
    if (out / 'bag').exists():
        raise LaunchError(f'{out / "bag"} already exists; choose a new --out folder (nothing is overwritten)')
    if not args.out and not args.no_record:  # runs/latest: the newest run that has a bag
        latest = out.parent / 'latest'
        try:
            if latest.is_symlink() or not latest.exists():
                latest.unlink(missing_ok=True)
                latest.symlink_to(out.name)
        except OSError:
            pass  # a convenience only
    free = shutil.disk_usage(out).free
    if free < MIN_FREE_BYTES:
        raise LaunchError(f'only {free // 2**20} MiB free under {out}; a run needs at least '
                          f'{MIN_FREE_BYTES // 2**20} MiB (about 17 MB per sim second)')
    return out.resolve()


def write_overrides(out: Path, plan: dict[str, Any]) -> Path:
    """The launcher's own parameter file (overrides and wiring), kept in OUT for the record.

    Given last on every node's command line, so its values win over the defaults and the
    scenario.
    """
    shared = plan['overrides'].get(scn.WILDCARD, {})
    values = {}
    for node, flat in plan['overrides'].items():
        if node == scn.WILDCARD:
            continue
        # a shared fact goes to every node that declares it, in that node's own section
        mine = {k: v for k, v in shared.items() if node in plan['shared'][k]}
        values[node] = {**mine, **flat}
    if 'recorder' in values:
        values['recorder'] = {**values['recorder'], 'output_dir': str(out / 'bag')}
    return graph_desc.write_params_file(out / 'launch_overrides.yaml', values)


def recorded_facts(resolved: dict[str, Any]) -> str:
    """The recorder's ``custom_data``: the user's pairs, then the shared facts the analysis
    needs (course: the oval's ``course.*`` or a ``course.file``; axle positions as
    ``l_f``/``l_r``), so it draws the run's own course."""
    from ssm_common.params import flatten
    pairs = dict(resolved['recorder'].custom_dict())
    plant = flatten(resolved[graph_desc.PLANT])
    for name, value in course_checks.course_facts(resolved[graph_desc.PLANT].course).items():
        pairs.setdefault(name, value)
    pairs.setdefault('l_f', repr(plant['vehicle.l_f']))
    pairs.setdefault('l_r', repr(plant['vehicle.l_r']))
    return ','.join(f'{k}={v}' for k, v in pairs.items())


def write_scenario_params(out: Path, plan: dict[str, Any]) -> Path:
    """The scenario as the nodes get it: one section per node, ``/**`` folded in (see
    ``graph.scenario_per_node``), kept in OUT beside the overrides."""
    names = [n.name for n in plan['nodes']]
    per_node = graph_desc.scenario_per_node(plan['scenario'].path, names)
    return graph_desc.write_params_file(out / 'scenario_params.yaml', per_node)


def composed_argv(names: list[str], files: list[Path]) -> list[str]:
    """Command line of ``ssm_bringup.compose`` with the nodes ``names`` and these files."""
    argv = [sys.executable, '-m', 'ssm_bringup.compose', '--nodes', ','.join(names), '--ros-args']
    for f in files:
        argv += ['--params-file', str(f)]
    return argv


def shared_process(owner: graph_desc.NodeSpec, specs: list[graph_desc.NodeSpec], scenario: Path, extra: Path,
                   log: Path, view: Path | None = None, *,
                   hosted: bool = False) -> NodeProcess:
    """One ``ssm_bringup.compose`` process running the nodes ``specs`` (and the live view
    with ``view``, its parameter file), supervised as ``owner``; ``hosted``: messages name
    the other nodes too (``vehicle_sim (with recorder)``)."""
    files = [f for spec in specs for f in graph_desc.param_files(spec)]
    files += [scenario, extra] + ([view] if view else [])
    names = [spec.name for spec in specs] + (['view'] if view else [])
    hosts = tuple(n for n in names if n != owner.name) if hosted else ()
    return NodeProcess(owner, composed_argv(names, files), log, hosts=hosts)


def composed_process(plan: dict[str, Any], scenario: Path, extra: Path, out: Path,
                     view: Path | None = None) -> NodeProcess:
    """``--compose``: one process (``ssm_bringup.compose``) with every node (and the live
    view with ``--foxglove``: ``view`` is its parameter file); it ends like the plant."""
    nodes = plan['nodes']
    plant = next(n for n in nodes if n.name == graph_desc.PLANT)
    return shared_process(plant, nodes, scenario, extra, out / 'logs' / 'graph.log', view)


def node_processes(plan: dict[str, Any], scenario: Path, extra: Path, out: Path,
                   view: Path | None = None, *, compose: bool = False,
                   recorder_process: str = 'plant') -> list[NodeProcess]:
    """The processes of a run: one per node, except that

    * ``compose``: every node in one process (``composed_process``);
    * ``recorder_process='plant'`` (the default): the recorder runs in the plant's process
      (``ssm_bringup.compose --nodes vehicle_sim,recorder``), where the plant hands it the
      plant's four 1 kHz outputs and the commands it receives (``compose.record_locally``):
      5 000 of the recorder's ~6 340 deliveries per sim second no longer cross DDS. The
      process is the plant's (its log ``OUT/logs/vehicle_sim.log``, its exit code the
      plant's), named ``vehicle_sim (with recorder)`` in messages. ``'own'``: the recorder
      in a process of its own on DDS subscriptions only, as on a robot;
    * ``view`` (``--foxglove``) rides on the recorder's readers, in whichever process the
      recorder runs, or is a process of its own when nothing records.
    """
    if compose:
        return [composed_process(plan, scenario, extra, out, view)]
    nodes = plan['nodes']
    by_name = {s.name: s for s in nodes}
    hosted = 'recorder' in by_name and recorder_process == 'plant'
    procs = []
    for spec in nodes:
        log = out / 'logs' / f'{spec.name}.log'
        if hosted and spec.name == 'recorder':
            continue
        if hosted and spec.name == graph_desc.PLANT:
            procs.append(shared_process(spec, [spec, by_name['recorder']], scenario, extra, log,
                                        view, hosted=True))
        elif spec.name == 'recorder' and view is not None:  # the view rides on its readers
            procs.append(shared_process(spec, [spec], scenario, extra, log, view))
        else:
            procs.append(NodeProcess(spec, node_argv(spec, graph_desc.param_files(spec)
                                                     + [scenario, extra]), log))
    if view is not None and 'recorder' not in by_name:
        procs.append(live_view.own_process(view, out))
    return procs


def take_domain(args: argparse.Namespace, out: Path) -> domains.DomainLease:
    """The run's own DDS domain (``--domain``), printed unless ``--quiet``."""
    try:
        lease = domains.acquire(domains.parse_mode(args.domain), dict(os.environ),
                                [n.name for n in graph_desc.load_graph()] + ['ssm_launcher'],
                                {'pid': os.getpid(), 'out': str(out)})
    except domains.DomainError as exc:
        raise LaunchError(str(exc)) from exc
    if lease.note:
        print(f'note: {lease.note}', file=sys.stderr)
    if not args.quiet or lease.note:
        print(f'domain:  {lease.domain} (inspect with ROS_DOMAIN_ID={lease.domain} scripts/topic list)',
              file=sys.stderr)
    return lease


def run(args: argparse.Namespace) -> int:
    plan = build_plan(args)
    out = prepare_out(args)
    lease = take_domain(args, out)
    try:
        return _run(args, plan, out, lease.domain)
    finally:
        lease.release()


def _run(args: argparse.Namespace, plan: dict[str, Any], out: Path, domain: int) -> int:
    extra = write_overrides(out, plan)
    scenario = write_scenario_params(out, plan)
    port = getattr(args, 'foxglove', None)
    view = live_view.params_file(port, out) if port is not None else None
    g = Graph(node_processes(plan, scenario, extra, out, view, compose=getattr(args, 'compose', False),
                             recorder_process=getattr(args, 'recorder_process', 'plant')))
    stop_signal: list[int] = []

    def on_signal(signum, _frame):
        stop_signal.append(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    progress = run_report.Progress(args.quiet, domain)
    t0 = time.monotonic()
    failed = None
    try:
        g.start({**os.environ, 'ROS_DOMAIN_ID': str(domain)})
        progress.start()
        plant = g.by_name(graph_desc.PLANT)
        while not stop_signal:
            progress.poll(time.monotonic() - t0)
            failed = g.first_failure()
            if failed is not None or plant.poll() == 0:
                break
    finally:
        progress.close()
        codes = g.stop(signal.SIGINT)
        for s, h in old.items():
            signal.signal(s, h)
    wall = time.monotonic() - t0
    stats = plant_stats(g.by_name(graph_desc.PLANT).log_path)
    summary = {'scenario': str(plan['scenario'].path), 'out': str(out), 'wall_time_s': round(wall, 3),
               'ros_domain_id': domain, 'exit_codes': codes, 'argv': sys.argv[1:],
               'plant': stats}
    try:
        (out / 'run.json').write_text(json.dumps(summary, indent=2))
    except OSError as exc:
        print(f'warning: cannot write {out / "run.json"}: {exc.strerror}', file=sys.stderr)
    if failed is not None:
        print(f'error: node {failed.label} ended with exit code {failed.poll()}; stopped the rest. '
              f'Its last lines ({failed.log_path}):', file=sys.stderr)
        for line in failed.last_lines():
            print(f'  {line}', file=sys.stderr)
        free = shutil.disk_usage(out).free
        if free < 2**20:  # the node's own message may not have fitted in its log
            print(f'error: the disk holding {out} is full ({free} B free); free some space, then '
                  f'run `scripts/bag repair {out / "bag"}`', file=sys.stderr)
        elif not args.no_record and not (out / 'bag' / 'metadata.yaml').exists():
            print(f'the bag was not closed: run `scripts/bag repair {out / "bag"}` to recover '
                  f'what was recorded', file=sys.stderr)
        return EXIT_NODE_FAILED
    recorded = not args.no_record
    if recorded:
        print(f'bag:     {out / "bag"}')
    if stop_signal:
        print(f'stopped by {signal.Signals(stop_signal[0]).name}; outputs in {out}'
              + (f'; `scripts/analyze {out / "bag"}` analyses what was recorded' if recorded else ''),
              file=sys.stderr)
        return 128 + stop_signal[0]
    code = analyse(out) if recorded and not args.no_analysis else EXIT_OK
    for line in run_report.end_summary(stats, out, recorded and not args.no_analysis):
        print(line)
    warning = run_report.realtime_warning(stats)
    if warning:
        print(warning, file=sys.stderr)
    return code


def analyse(out: Path) -> int:
    """Run the analysis on the run's bag and print its summary table."""
    cmd = [sys.executable, '-m', 'ssm_analysis.cli', str(out / 'bag'), '--out', str(out)]
    return subprocess.call(cmd)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.list_scenarios:
        for name in scn.available():
            print(f'{name:20s} {scn.load(scn.resolve(name)).description}')
        return EXIT_OK
    try:
        return run(args)
    except LaunchError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == '__main__':
    sys.exit(main())
