"""A recorded 2 s run played back (``scripts/bag play``) and replayed (``scripts/replay``).

One short recorded run serves every test. Playback in lockstep into a keep-all subscriber:
every message of every topic arrives, in the recorded order, with the recorded bytes; the
generated ``--clock`` is monotonic and equals the recorded sim clock. Replay with the
recorded parameters is byte-identical to the recorded commands; with a changed steering
ratio it reports what differs.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from graph_runner import run_launcher
from ssm_bag import open_bag
from ssm_common import raw_cdr
from ssm_common.msg_class import message_class

pytestmark = [pytest.mark.e2e, pytest.mark.slow]  # records or plays a run of the whole graph

PLAY = [sys.executable, '-m', 'ssm_playback.play']
REPLAY = [sys.executable, '-m', 'ssm_playback.replay_cli']


@pytest.fixture(scope='module')
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp('recorded') / 'run'
    res = run_launcher(['--duration', '2', '--no-analysis', '--out', str(out)])
    assert res.returncode == 0, res.stderr
    return out


def _subscribe_all(ros_context, topics: dict[str, str]):
    """A keep-all reliable subscriber on every topic; returns (executor, received bytes)."""
    import rclpy
    node = rclpy.create_node('playback_sink', context=ros_context)
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got: dict[str, list[bytes]] = {t: [] for t in topics}
    for topic, msgtype in topics.items():
        node.create_subscription(message_class(msgtype), topic, got[topic].append, qos, raw=True)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    return ex, got


def _play_into(ex, got, argv, expected_total, timeout=180.0):
    proc = subprocess.Popen(PLAY + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ), stdin=subprocess.DEVNULL)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
            if proc.poll() is not None and sum(map(len, got.values())) >= expected_total:
                break
        # what the player sent before it exited: it waited for every subscriber's acknowledgement
        # (--wait-for-all-acked), so all of it is in our reader's queue; take it to the end
        idle = 0
        while idle < 5 and time.monotonic() < deadline:
            before = sum(map(len, got.values()))
            ex.spin_once(timeout_sec=0.05)
            idle = idle + 1 if sum(map(len, got.values())) == before else 0
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out, err


@pytest.mark.parametrize('window', [[], ['--lockstep-window', '300']])
def test_lockstep_playback_delivers_every_recorded_message_with_its_bytes(run_dir, ros_context,
                                                                         window):
    bag = open_bag(run_dir / 'bag')
    topics = bag.topics()
    recorded = {t: [d for _, d in bag.read_raw(t)] for t in topics}
    clock_recorded = [t for t, _ in bag.read_raw('/clock')]
    ex, got = _subscribe_all(ros_context, topics)
    code, out, err = _play_into(ex, got, [str(run_dir), '--lockstep', '--clock', '--quiet',
                                          '--wait-for-subscribers', '1'] + window,
                                sum(map(len, recorded.values())))
    assert code == 0, err
    assert 'played' in out
    for topic in sorted(set(topics) - {'/clock'}):
        assert len(got[topic]) == len(recorded[topic]), topic
        assert got[topic] == recorded[topic], f'{topic}: bytes or order differ'
    clock = [raw_cdr.clock_ns(d) for d in got['/clock']]
    assert all(b > a for a, b in zip(clock, clock[1:]))  # monotonic
    assert clock == clock_recorded  # the bag's time, 1 kHz: the recorded sim clock


def test_paced_playback_with_offset_topics_and_remap(run_dir, ros_context):
    """Paced (x4) from 1.5 s, one topic remapped: every message from the offset on arrives,
    the last ones too (seen lost under load before the player waited for the acknowledgements
    at the end: the writer went away with them)."""
    bag = open_bag(run_dir / 'bag')
    want = [d for t, d in bag.read_raw('/ssm/vehicle/joint_states') if t >= 1_500_000_000]
    ex, got = _subscribe_all(ros_context, {'/replayed/joints': 'sensor_msgs/msg/JointState',
                                           '/clock': 'rosgraph_msgs/msg/Clock'})
    code, out, err = _play_into(ex, got, [
        str(run_dir), '--rate', '4', '--start-offset', '1.5', '--quiet',
        '--topics', '/ssm/vehicle/joint_states', '--remap',
        '/ssm/vehicle/joint_states:=/replayed/joints', '--wait-for-subscribers', '1'], len(want))
    assert code == 0, err
    assert 'warning' not in err, err
    assert got['/replayed/joints'] == want
    assert got['/clock'] == []  # not asked for: /clock was not played


def test_a_damaged_bag_is_refused_with_the_repair_hint(run_dir, tmp_path):
    bag = tmp_path / 'bag'
    shutil.copytree(run_dir / 'bag', bag)
    mcap = next(bag.glob('*.mcap'))
    with mcap.open('r+b') as f:
        f.truncate(mcap.stat().st_size // 2)
    res = subprocess.run(PLAY + [str(bag), '--quiet'], capture_output=True, text=True,
                         timeout=60, stdin=subprocess.DEVNULL)
    assert res.returncode == 2
    assert 'scripts/bag repair' in res.stderr and res.stderr.count('\n') == 1


@pytest.mark.parametrize('argv, words', [
    (['--rate', '0'], ['--rate', '> 0']),
    (['--topics', '/nope'], ['/nope', 'available']),
    (['--start-offset', '99'], ['--start-offset', 'lasts only']),
    (['--lockstep', '--lockstep-window', '0'], ['--lockstep-window', '(0, 900] ms']),
    (['--lockstep', '--lockstep-window', '901'], ['--lockstep-window', '(0, 900] ms']),
    (['--wait-for-all-acked', '-1'], ['--wait-for-all-acked', '>= 0 ms']),
])
def test_bad_options_are_one_line_and_exit_2(run_dir, argv, words):
    res = subprocess.run(PLAY + [str(run_dir)] + argv, capture_output=True, text=True,
                         timeout=60, stdin=subprocess.DEVNULL)
    assert res.returncode == 2, res.stderr
    for w in words:
        assert w in res.stderr


def test_replay_with_the_recorded_parameters_is_identical(run_dir, tmp_path):
    res = subprocess.run(REPLAY + [str(run_dir), '--out', str(tmp_path / 'same')],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert ': identical' in res.stdout
    report = json.loads((tmp_path / 'same' / 'comparison.json').read_text())
    assert report['identical'] and report['commands']['identical'] == 2000
    replayed = open_bag(tmp_path / 'same' / 'bag')
    recorded = open_bag(run_dir / 'bag')
    for topic in ('/ssm/controller/command', '/ssm/controller/log'):
        assert list(replayed.read_raw(topic)) == list(recorded.read_raw(topic))


def test_replay_with_a_changed_ratio_says_what_differs(run_dir, tmp_path):
    res = subprocess.run(REPLAY + [str(run_dir), '--out', str(tmp_path / 'r15'),
                                   '--param', 'controller.rear_ratio=-1.5'],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    report = json.loads((tmp_path / 'r15' / 'comparison.json').read_text())
    assert not report['identical'] and report['changed_parameters'] == {'rear_ratio': -1.5}
    cmd = report['commands']
    # open loop, the arm law does not involve the ratio: its targets are unchanged, while the
    # steering target is -1.5/-2 of the recorded one wherever the arm is not at 0
    assert cmd['arm_target']['differ'] == 0
    assert cmd['steer_target']['differ'] > 0 and cmd['steer_target']['max_abs'] > 0.01
    rec = open_bag(run_dir / 'bag')
    steer = [raw_cdr.read_joint_state(d).position[1] for _, d in rec.read_raw('/ssm/controller/command')]
    assert cmd['steer_target']['max_abs'] == pytest.approx(max(abs(s) for s in steer) / 4, rel=1e-9)
    assert f'{cmd["differ"]} of 2000 commands differ' in res.stdout
    assert (tmp_path / 'r15' / 'replay.png').stat().st_size > 10_000


def test_replay_refuses_a_bad_parameter(run_dir, tmp_path):
    res = subprocess.run(REPLAY + [str(run_dir), '--out', str(tmp_path / 'x'),
                                   '--param', 'controller.kp=9'],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert 'kp' in res.stderr and '[0, 5]' in res.stderr
    assert not (tmp_path / 'x').exists()


def _resolve(msg, parts):
    for p in parts:
        msg = msg[p] if isinstance(p, int) else getattr(msg, p)
    return msg


def test_the_foxglove_layout_references_only_what_a_recorded_bag_has(run_dir):
    """foxglove/ssm.json (shipped): every topic and field path it names exists in a recorded
    bag, with a number at its end, and each named scalar (``.position[i]``) is the one its
    label names."""
    from pathlib import Path
    from ssm_view.layout import named_label, referenced_paths, split_path
    doc = json.loads((Path(__file__).resolve().parents[2] / 'foxglove' / 'ssm.json').read_text())
    bag = open_bag(run_dir / 'bag')
    topics = set(bag.topics())
    paths = referenced_paths(doc)
    assert len(paths) >= 15
    named_topics = set()
    for path, label in paths:
        topic, parts = split_path(path, topics)
        _, first = next(iter(bag.read(topic)))
        value = _resolve(first, parts)  # AttributeError / IndexError: the path is wrong
        if parts:
            assert isinstance(value, (int, float, str)), f'{path} is not a value'
        named = named_label(path)
        if named is not None:
            assert first.name[named[1]] == label, f'{path} is {first.name[named[1]]}, not {label}'
            named_topics.add(topic)
    assert named_topics == {'/ssm/controller/log', '/ssm/vehicle/tyre_state'}
    assert {split_path(p, topics)[0] for p, _ in paths} >= {
        '/ssm/camera/image_raw', '/ssm/vehicle/odom', '/ssm/mocap/markers',
        '/ssm/controller/state'}


def test_the_shipped_layout_is_what_the_generator_makes_of_a_recorded_bag(run_dir, tmp_path):
    from pathlib import Path
    from ssm_view.layout import main
    assert main([str(run_dir), str(tmp_path / 'ssm.json')]) == 0
    shipped = Path(__file__).resolve().parents[2] / 'foxglove' / 'ssm.json'
    assert (tmp_path / 'ssm.json').read_text() == shipped.read_text()


def test_loop_plays_again_until_ctrl_c_stops_it_cleanly(run_dir, ros_context):
    import signal
    ex, got = _subscribe_all(ros_context, {'/ssm/controller/log': 'sensor_msgs/msg/JointState'})
    proc = subprocess.Popen(PLAY + [str(run_dir), '--loop', '--rate', '20', '--quiet',
                                    '--topics', '/ssm/controller/log',
                                    '--wait-for-subscribers', '1'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ), stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while len(got['/ssm/controller/log']) < 450 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert 'stopped by SIGINT' in out
    recorded = [d for _, d in open_bag(run_dir / 'bag').read_raw('/ssm/controller/log')]
    log = got['/ssm/controller/log']
    assert len(log) >= 450 and log[:400] == recorded + recorded  # twice through, in order
