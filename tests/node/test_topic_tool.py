"""scripts/topic (ssm_tools.topic_tool) against publishers of this test process.

The tool runs as a subprocess; it inherits this process's DDS domain and localhost-only
discovery from ``os.environ`` (tests/conftest.py), so it sees exactly these publishers.
"""
from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from geometry_msgs.msg import Pose, PoseArray
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import Image
from std_msgs.msg import String

from ssm_common import qos
from ssm_tools.topic_tool import message_to_yaml

pytestmark = pytest.mark.node

ROOT = Path(__file__).resolve().parents[2]
CHATTER = '/topic_tool_test/chatter'
MARKERS = '/topic_tool_test/markers'
LATCHED = '/topic_tool_test/latched'
STAMPED = '/topic_tool_test/stamped'  # 50 Hz of wall time, stamps 1 ms apart: 1 kHz of sim time
NODE = 'topic_tool_test_pub'


def _markers() -> PoseArray:
    msg = PoseArray()
    msg.header.frame_id = 'mocap'
    msg.header.stamp.sec = 3
    msg.poses = [Pose(), Pose()]
    msg.poses[0].position.x, msg.poses[0].position.y = 0.25, -0.5
    msg.poses[1].position.x = math.nan
    return msg


@pytest.fixture(scope='module')
def publishers():
    """chatter (reliable volatile, 50 Hz), markers (qos.stream, 50 Hz), latched (once)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(NODE, context=context)
    chatter = node.create_publisher(String, CHATTER, QoSProfile(depth=10))
    markers = node.create_publisher(PoseArray, MARKERS, qos.stream())
    stamped = node.create_publisher(PoseArray, STAMPED, qos.stream())
    node.create_publisher(String, LATCHED, qos.latched()).publish(String(data='latched-once'))
    stop = threading.Event()

    def loop() -> None:
        hello, poses, sim = String(data='hello'), _markers(), PoseArray()
        k = 0
        while not stop.wait(0.02):
            chatter.publish(hello)
            markers.publish(poses)
            k += 1
            sim.header.stamp.sec, sim.header.stamp.nanosec = divmod(k * 1_000_000, 1_000_000_000)
            stamped.publish(sim)
    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        stop.set()
        thread.join()
        node.destroy_node()
        rclpy.shutdown(context=context)


def tool(*args: str, wrapper: bool = False) -> subprocess.CompletedProcess:
    """Run the tool to completion (30 s guard against a hang)."""
    cmd = [str(ROOT / 'scripts' / 'topic')] if wrapper else [sys.executable, '-m', 'ssm_tools.topic_tool']
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=60,
                          env=dict(os.environ))


def test_list_through_the_wrapper(publishers):
    res = tool('list', '-t', '--spin-time', '1', wrapper=True)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert f'{CHATTER} [std_msgs/msg/String]' in lines
    assert f'{MARKERS} [geometry_msgs/msg/PoseArray]' in lines
    assert f'{LATCHED} [std_msgs/msg/String]' in lines
    assert lines == sorted(lines)


def test_echo_once(publishers):
    res = tool('echo', CHATTER, '--once')
    assert res.returncode == 0, res.stderr
    assert res.stdout == 'data: hello\n---\n'


def test_echo_nested_message_and_no_arr(publishers):
    res = tool('echo', MARKERS, '--once')
    assert res.returncode == 0, res.stderr
    body, rest = res.stdout.split('---\n')
    assert rest == ''
    doc = yaml.safe_load(body)
    assert doc['header'] == {'stamp': {'sec': 3, 'nanosec': 0}, 'frame_id': 'mocap'}
    assert doc['poses'][0] == {'position': {'x': 0.25, 'y': -0.5, 'z': 0.0},
                               'orientation': {'x': 0.0, 'y': 0.0, 'z': 0.0, 'w': 1.0}}
    assert math.isnan(doc['poses'][1]['position']['x'])
    short = tool('echo', MARKERS, '--count', '3', '--no-arr')
    assert short.returncode == 0, short.stderr
    docs = short.stdout.split('---\n')
    assert len(docs) == 4 and docs[-1] == ''
    assert all(yaml.safe_load(d)['poses'] == '<sequence type: geometry_msgs/msg/Pose, length: 2>'
               for d in docs[:3])


def test_echo_takes_durability_from_the_publisher(publishers):
    # published once before the tool started: only a transient-local subscription gets it
    res = tool('echo', LATCHED, '--once')
    assert res.returncode == 0, res.stderr
    assert res.stdout == 'data: latched-once\n---\n'


def test_hz_reports_like_ros2_topic_hz(publishers):
    proc = subprocess.Popen([sys.executable, '-m', 'ssm_tools.topic_tool', 'hz', CHATTER,
                             '--window', '5'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ))
    try:
        lines = []
        for line in proc.stdout:
            lines.append(line)
            if 'window: 6' in line:
                break
        text = ''.join(lines)
        assert re.search(r'^average rate: \d+\.\d{3}\n\tmin: \d+\.\d{3}s max: \d+\.\d{3}s '
                         r'std dev: \d+\.\d{5}s window: 6$', text, re.M), text
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0


def test_info(publishers):
    res = tool('info', CHATTER)
    assert res.returncode == 0, res.stderr
    assert res.stdout == 'Type: std_msgs/msg/String\nPublisher count: 1\nSubscription count: 0\n'
    verbose = tool('info', MARKERS, '--verbose')
    assert verbose.returncode == 0, verbose.stderr
    out = verbose.stdout
    assert out.startswith('Type: geometry_msgs/msg/PoseArray\n\nPublisher count: 1\n\n')
    for text in (f'Node name: {NODE}', 'Endpoint type: PUBLISHER', 'Reliability: RELIABLE',
                 'Durability: TRANSIENT_LOCAL', 'Subscription count: 0'):
        assert text in out


def test_unknown_topic_lists_the_topics_seen(publishers):
    res = tool('echo', '/topic_tool_test/nope')  # waits the default 5 s: discovery can take 3
    assert res.returncode == 1
    assert "unknown topic '/topic_tool_test/nope'" in res.stderr
    assert CHATTER in res.stderr and MARKERS in res.stderr
    assert res.stdout == ''


def test_yaml_of_arrays_like_ros2cli():
    img = Image(height=1, width=200, encoding='mono8', step=200, data=bytes(range(200)))
    full = yaml.safe_load(message_to_yaml(img))
    assert full['data'] == list(range(128)) + ['...']
    assert yaml.safe_load(message_to_yaml(img, truncate=None))['data'] == list(range(200))
    assert yaml.safe_load(message_to_yaml(img, no_arr=True))['data'] == \
        '<sequence type: uint8, length: 200>'
    odom = yaml.safe_load(message_to_yaml(Odometry(), no_arr=True))
    assert odom['pose']['covariance'] == '<array type: double[36]>'
    assert yaml.safe_load(message_to_yaml(Odometry()))['pose']['covariance'] == [0.0] * 36
    assert yaml.safe_load(message_to_yaml(img, no_str=True))['encoding'] == '<string length: <5>>'


def test_hz_sim_time_counts_per_second_of_the_stamps(publishers):
    proc = subprocess.Popen([sys.executable, '-m', 'ssm_tools.topic_tool', 'hz', STAMPED,
                             '--window', '5', '--sim-time'], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    try:
        rates = []
        for line in proc.stdout:  # a best-effort subscription may miss a message: then 833
            if line.startswith('average rate (sim time): '):
                rates.append(line.split(': ')[1].strip())
                if rates[-1] == '1000.000' or len(rates) == 5:
                    break
        assert '1000.000' in rates, rates
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    res = tool('hz', CHATTER, '--sim-time')
    assert res.returncode == 1 and 'has no header stamp; --sim-time needs one' in res.stderr


def test_echo_volatile_skips_the_history_of_a_latched_topic(publishers):
    assert 'latched-once' in tool('echo', LATCHED, '--once').stdout  # the history, by default
    proc = subprocess.Popen([sys.executable, '-m', 'ssm_tools.topic_tool', 'echo', LATCHED,
                             '--once', '--qos-durability', 'volatile'], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    try:
        # readiness: the tool's volatile subscription shows in the graph (so it has
        # initialised rclpy and its SIGINT handling is in place; the transient-local one of
        # the line above may linger there a while); up to 60 s of discovery under load
        deadline = time.monotonic() + 60
        while not any(i.qos_profile.durability == DurabilityPolicy.VOLATILE
                      for i in publishers.get_subscriptions_info_by_topic(LATCHED)):
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
            time.sleep(0.05)
        # matched: a transient-local history would arrive now; volatile gets nothing, and
        # --once keeps waiting. 1 s of nothing is the stated window.
        with pytest.raises(subprocess.TimeoutExpired):
            proc.wait(timeout=1.0)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0 and 'latched-once' not in out
    finally:
        if proc.poll() is None:
            proc.kill()
