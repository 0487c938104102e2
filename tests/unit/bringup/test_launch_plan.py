"""The launcher's plan: a bad value is blamed on where it came from."""
from __future__ import annotations

import pytest

from ssm_bringup import launcher, run_report


def _refusal(argv: list[str]) -> str:
    with pytest.raises(launcher.LaunchError) as exc:
        launcher.build_plan(launcher.parse_args(argv))
    return str(exc.value)


def test_a_bad_override_is_blamed_on_the_command_line_not_the_scenario():
    # the scenario sets friction.model too; the bad value is the command line's
    msg = _refusal(['--param', 'vehicle_sim.friction.model=dry'])
    assert msg.startswith('command line (--param or a run option): vehicle_sim.friction.model: '), msg
    assert 'high_speed.yaml' not in msg and "'dry' is not one of variable, static" in msg


def test_a_bad_scenario_value_is_still_blamed_on_its_line(tmp_path):
    sc = tmp_path / 's.yaml'
    sc.write_text('controller:\n  ros__parameters:\n    kp: 9.0\n')
    assert _refusal(['--scenario', str(sc), '--duration', '1']).startswith(f'{sc}:3: controller.kp')


@pytest.mark.parametrize('argv', [['--duration', '0'], ['--laps', '0']])
def test_zero_length_says_that_zero_means_no_end(argv):
    msg = _refusal(argv)
    assert 'needs an end' in msg and 'mean "no end"' in msg and 'in the scenario' not in msg


def _stats(mode='realtime', steps=3000, behind=0, late=0, lag=1.0):
    return {'mode': mode, 'steps': steps, 'steps_over_2ms': behind, 'late_steps': late,
            'worst_lag_ms': lag}


def test_a_realtime_run_that_fell_behind_is_flagged_with_its_figures():
    msg = run_report.realtime_warning(_stats(behind=2409, late=2972, lag=243.4))
    assert msg.startswith('warning: realtime run fell behind the wall clock: 2409 of 3000 steps')
    assert '(80.3 %), 2972 late commands, worst lag 243.4 ms' in msg and 'lockstep' in msg
    assert run_report.realtime_warning(_stats(behind=30)) is None  # 1 %: within the target
    assert run_report.realtime_warning(_stats(behind=31)) is not None
    assert run_report.realtime_warning(_stats(mode='lockstep', behind=2000)) is None
    assert run_report.realtime_warning(None) is None  # no stats line (plant failed early)


def test_progress_to_a_log_file_is_a_plain_line_every_5_s(capsys):
    p = run_report.Progress(quiet=False, domain=0)
    assert not p.tty  # pytest's captured stderr is no terminal
    p._node = object()  # noqa: SLF001 - no ROS here: feed the status by hand
    p._ex = type('Ex', (), {'spin_once': lambda self, timeout_sec: None})()  # noqa: SLF001
    p.last = {'sim_time': 1.5, 'real_time_factor': 0.8, 'lap': 1, 'speed': 2.0}
    for wall in (0.0, 1.0, 4.9, 5.0, 9.9, 10.2):
        p.poll(wall)
    p.poll(11.0)
    p._node = None  # noqa: SLF001 - nothing to destroy
    p.close()  # the final state is printed too
    err = capsys.readouterr().err
    assert '\r' not in err
    assert [line.split('wall')[1].strip() for line in err.splitlines()] == ['0.0 s', '5.0 s', '10.2 s', '11.0 s']


def test_a_misspelt_name_gets_a_suggestion(tmp_path):
    sc = tmp_path / 's.yaml'
    sc.write_text('vehicle_sim:\n  ros__parameters:\n    sim:\n      duratoin: 2.0\n')
    msg = _refusal(['--scenario', str(sc)])
    assert f"{sc}:4: unknown parameter 'sim.duratoin' of node vehicle_sim (did you mean 'sim.duration'?)" in msg
    msg = _refusal(['--param', 'controller.kpp=1.0'])
    assert msg.startswith("--param controller.kpp: unknown parameter (did you mean 'kp'?)"), msg


@pytest.mark.parametrize('tail,expect', [('', {'mode': 'lockstep', 'steps': 5}),
                                         ('\x1b[0m', {'mode': 'lockstep', 'steps': 5}),
                                         (' [custom suffix]', {'mode': 'lockstep', 'steps': 5}),
                                         ('CUT', None)])
def test_plant_stats_survive_colour_codes_and_a_cut_line(tmp_path, tail, expect):
    from ssm_bringup.processes import plant_stats
    line = '[INFO] [1.0] [vehicle_sim]: run stats: {"mode": "lockstep", "steps": 5}'
    if tail == 'CUT':
        line = line[:-5]
        tail = ''
    log = tmp_path / 'vehicle_sim.log'
    log.write_text('first line\n' + line + tail + '\n')
    assert plant_stats(log) == expect
    assert plant_stats(tmp_path / 'missing.log') is None


def test_runs_latest_follows_only_runs_that_record_a_bag(tmp_path, monkeypatch):
    # a --no-record run left runs/latest at a folder without a bag, and the README's
    # example on runs/latest/bag then failed
    monkeypatch.chdir(tmp_path)
    first = launcher.prepare_out(launcher.parse_args([]))
    assert (tmp_path / 'runs' / 'latest').resolve() == first
    import time
    time.sleep(1.1)  # the default folder is named by the second
    second = launcher.prepare_out(launcher.parse_args(['--no-record']))
    assert second != first and (tmp_path / 'runs' / 'latest').resolve() == first


@pytest.mark.parametrize('argv,message', [
    (['--seed', '-1'], r'--seed -1: expected an integer 0\.\.2147483647'),
    (['--scenario', 'low_speed.yaml'], r'given by name: --scenario low_speed'),
    (['--domain', 'x'], r'expected auto, env or a domain id 0\.\.232'),
])
def test_bad_run_options_are_refused_naming_the_allowed_values(argv, message):
    with pytest.raises(launcher.LaunchError, match=message):
        launcher.build_plan(launcher.parse_args(argv))


def test_help_lists_the_exit_codes_without_markup(capsys):
    with pytest.raises(SystemExit):
        launcher.parse_args(['--help'])
    text = capsys.readouterr().out
    assert 'exit codes:' in text and '130/143' in text and '``' not in text


def test_the_plants_start_line_names_the_runs_end():
    from ssm_vehicle_sim.node import run_end
    assert run_end(0.0, 3) == '3 laps'
    assert run_end(2.5, 0) == '2500 steps (2.5 s)'
    assert run_end(0.0, 0) == 'until stopped'


def test_a_foxglove_port_taken_or_out_of_range_is_refused_before_anything_starts():
    import socket
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        msg = _refusal(['--foxglove', str(port), '--duration', '1'])
        assert msg.startswith(f'--foxglove {port}: cannot serve on 127.0.0.1:{port}'), msg
        assert f'--foxglove {port + 1}' in msg
    assert 'expected a TCP port 0..65535' in _refusal(['--foxglove', '70000', '--duration', '1'])
    launcher.build_plan(launcher.parse_args(['--foxglove', '0', '--duration', '1']))  # any port


def test_a_recording_run_hosts_the_view_in_the_recorders_process(tmp_path):
    """--foxglove: beside the recorder when recording (no view process), else its own."""
    from ssm_bringup import live_view
    view = live_view.params_file(9999, tmp_path)
    assert 'port: 9999' in view.read_text()
    argv = launcher.composed_argv(['recorder', 'view'], [view])
    assert argv[1:5] == ['-m', 'ssm_bringup.compose', '--nodes', 'recorder,view']
    assert argv[-2:] == ['--params-file', str(view)]
    own = live_view.own_process(view, tmp_path)
    assert own.name == 'view' and own.log_path == tmp_path / 'logs' / 'view.log'
    assert own.argv[-2:] == ['--params-file', str(view)]


def _processes(tmp_path, argv: list[str]):
    args = launcher.parse_args(argv + ['--duration', '1'])
    plan = launcher.build_plan(args)
    view = None
    if args.foxglove is not None:
        from ssm_bringup import live_view
        view = live_view.params_file(args.foxglove, tmp_path)
    return launcher.node_processes(plan, tmp_path / 's.yaml', tmp_path / 'o.yaml', tmp_path, view,
                                   compose=args.compose, recorder_process=args.recorder_process)


def _nodes_of(proc) -> list[str]:
    return proc.argv[proc.argv.index('--nodes') + 1].split(',') if '--nodes' in proc.argv else []


def test_a_recording_run_hosts_the_recorder_in_the_plants_process(tmp_path):
    """Default: four processes, the plant's running vehicle_sim and recorder (both nodes'
    parameter files, the plant's log), named with both; ``--recorder-process own``: five."""
    procs = {p.name: p for p in _processes(tmp_path, [])}
    assert sorted(procs) == ['camera', 'controller', 'mocap', 'vehicle_sim']
    plant = procs['vehicle_sim']
    assert _nodes_of(plant) == ['vehicle_sim', 'recorder']
    assert plant.label == 'vehicle_sim (with recorder)'
    assert plant.log_path == tmp_path / 'logs' / 'vehicle_sim.log'
    files = [plant.argv[i + 1] for i, a in enumerate(plant.argv) if a == '--params-file']
    assert any(f.endswith('/vehicle_sim.yaml') for f in files)
    assert any(f.endswith('/recorder.yaml') for f in files), files
    own = {p.name: p for p in _processes(tmp_path, ['--recorder-process', 'own'])}
    assert sorted(own) == ['camera', 'controller', 'mocap', 'recorder', 'vehicle_sim']
    assert not _nodes_of(own['vehicle_sim']) and own['vehicle_sim'].label == 'vehicle_sim'
    # nothing to host without a recorder; --compose has every node in one process anyway
    bare = {p.name: p for p in _processes(tmp_path, ['--no-record'])}
    assert sorted(bare) == ['camera', 'controller', 'mocap', 'vehicle_sim']
    assert not _nodes_of(bare['vehicle_sim'])
    (one,) = _processes(tmp_path, ['--compose'])
    assert _nodes_of(one) == ['vehicle_sim', 'camera', 'controller', 'mocap', 'recorder']


def test_the_live_view_rides_with_the_recorder_wherever_it_runs(tmp_path):
    procs = {p.name: p for p in _processes(tmp_path, ['--foxglove', '0'])}
    assert 'view' not in procs and _nodes_of(procs['vehicle_sim']) == ['vehicle_sim', 'recorder', 'view']
    own = {p.name: p for p in _processes(tmp_path, ['--foxglove', '0', '--recorder-process', 'own'])}
    assert 'view' not in own and _nodes_of(own['recorder']) == ['recorder', 'view']
    bare = {p.name: p for p in _processes(tmp_path, ['--foxglove', '0', '--no-record'])}
    assert 'view' in bare and not _nodes_of(bare['vehicle_sim'])
