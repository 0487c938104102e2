"""The recorder beside the plant in one process (``./scripts/run``'s default hosting).

``ssm_bringup.compose.record_locally`` hands the plant's four 1 kHz outputs and the commands
it receives to the recorder from the plant's callbacks (``VehicleSimNode.hand_over``,
``RecorderNode.take_locally``), so the recorder has no DDS reader of them. Checked here with
the real plant, camera and controller nodes and a recorder on one executor (private
Context): the recorder subscribes to none of those five topics, the bag holds every step of
them with the bytes a DDS subscriber of the same run received, lockstep progress still
reaches the plant, and the two hooks refuse a topic they cannot hand over, naming the ones
they can.
"""
from __future__ import annotations

import json

import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from nav_msgs.msg import Odometry

from inprocess_graph import Graph
from ssm_bag.reader import open_bag
from ssm_bringup.compose import record_locally
from ssm_common import qos
from ssm_vehicle_sim.node import LOCAL_TOPICS

pytestmark = pytest.mark.node

STEPS = 300
#: the recorded topics of the in-process graph (no mocap here)
TOPICS = ['/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
          '/ssm/camera/image_raw', '/ssm/camera/camera_info', '/ssm/controller/command',
          '/ssm/controller/log', '/ssm/controller/state']


def _recorder(ros_context, out, native=True):
    from ssm_recorder.node import RecorderNode
    return RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output_dir', value=str(out)), Parameter('topics', value=TOPICS),
        Parameter('native', value=native)])


@pytest.mark.slow
@pytest.mark.parametrize('mode,native', [('lockstep', True), ('realtime', True),
                                         ('lockstep', False)])
def test_the_plant_hands_its_messages_to_the_recorder_without_dds(ros_context, tmp_path, mode,
                                                                  native):
    """Both clock modes (realtime: steps on a wall-clock timer, commands handed over as
    they come, late or not) and both cores (native: the other topics taken by its C thread,
    the hand-over a C call): every state reaches the bag once, as DDS delivered it."""
    g = Graph(ros_context, {
        'vehicle_sim': {'ros.wait_for_nodes': ['camera', 'controller', 'recorder'],
                        'ros.followers': ['/ssm/recorder/progress'],
                        'sim.duration': STEPS / 1000.0, 'sim.clock_mode': mode,
                        'sim.realtime_factor': 0.5},
        'camera': {}, 'controller': {}}, scenario='high_speed')
    rec = _recorder(ros_context, tmp_path / 'bag', native)
    assert rec.native is native
    plant = g['vehicle_sim']
    taken = record_locally([rec, plant])
    assert taken == list(LOCAL_TOPICS)
    subscribed = rec.subscribed_topics()
    assert subscribed == {s.topic_name for s in rec.subscriptions} or native
    assert not subscribed & set(LOCAL_TOPICS), subscribed
    assert {'/ssm/camera/image_raw', '/ssm/controller/log'} <= subscribed  # the others' topics
    wire: dict[str, list[bytes]] = {'/ssm/vehicle/odom': [], '/ssm/controller/command': []}
    for topic, cls in (('/ssm/vehicle/odom', Odometry), ('/ssm/controller/command', JointState)):
        plant.create_subscription(cls, topic, wire[topic].append, qos.stream(), raw=True)
    g.executor.add_node(rec)
    try:
        # the plant ends only when the recorder's progress reached its last step: lockstep
        # progress works from the handed-over messages
        g.spin_until(lambda: g.stop.event.is_set(), 300, f'{STEPS} lockstep steps')
        # realtime: a frame the controller answered late may have no command at the end
        g.spin_until(lambda: len(wire['/ssm/vehicle/odom']) >= STEPS, 30, 'the wire copies')
        g.spin_for(0.3)  # the last answers reach the recorder and the wire copy as well
        g.executor.remove_node(rec)
        rec.close()
    finally:
        g.close()
        rec.destroy_node()
    report = json.loads((tmp_path / 'bag' / 'recording_report.json').read_text())
    assert report['all_ok'], report
    bag = open_bag(tmp_path / 'bag')
    counts = bag.counts()
    for topic in LOCAL_TOPICS:
        if mode == 'lockstep' or topic != '/ssm/controller/command':
            assert counts[topic] == STEPS, (topic, counts)
    assert counts['/ssm/controller/command'] > STEPS // 2, counts
    for topic, received in wire.items():
        recorded = [bytes(d) for _, d in bag.read_raw(topic)]
        assert recorded == received, topic  # the same bytes, in the same order


@pytest.mark.parametrize('native', [True, False])
def test_progress_flows_when_every_recorded_topic_is_handed_over(ros_context, tmp_path, native):
    """Only the plant's own topics recorded (``scripts/bench``'s ``plant_only``): no topic is
    left to wait for a DDS match, and the lockstep plant still gets its progress (the native
    core's publisher was left disabled once: the plant stopped at its follower window)."""
    from ssm_recorder.node import RecorderNode
    g = Graph(ros_context, {
        'vehicle_sim': {'ros.wait_for_nodes': ['camera', 'controller', 'recorder'],
                        'ros.followers': ['/ssm/recorder/progress'],
                        'sim.duration': 0.1},
        'camera': {}, 'controller': {}}, scenario='high_speed')
    rec = RecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path / 'bag')),
        Parameter('topics', value=list(LOCAL_TOPICS)), Parameter('native', value=native)])
    assert record_locally([rec, g['vehicle_sim']]) == list(LOCAL_TOPICS)
    assert rec.subscribed_topics() == set()
    g.executor.add_node(rec)
    try:
        g.spin_until(lambda: g.stop.event.is_set(), 60, '100 lockstep steps')
        g.executor.remove_node(rec)
        rec.close()
    finally:
        g.close()
        rec.destroy_node()
    assert open_bag(tmp_path / 'bag').counts()['/clock'] == 100


def test_a_topic_that_cannot_be_handed_over_is_refused_naming_the_allowed_ones(ros_context, tmp_path):
    rec = _recorder(ros_context, tmp_path / 'bag')
    try:
        with pytest.raises(KeyError, match=r'/ssm/mocap/markers is not recorded; '
                                            r'recorded: /clock, /ssm/vehicle/odom'):
            rec.take_locally('/ssm/mocap/markers')
        rec.take_locally('/clock')
        with pytest.raises(KeyError, match='/clock is handed over already'):
            rec.take_locally('/clock')  # taken already
    finally:
        rec.close()
        rec.destroy_node()
    g = Graph(ros_context, {'vehicle_sim': {'ros.wait_for_nodes': [], 'ros.followers': []}})
    try:
        with pytest.raises(KeyError, match=r'/ssm/camera/image_raw: the plant hands over only '
                                            r'/clock, /ssm/vehicle/odom, '):
            g['vehicle_sim'].hand_over('/ssm/camera/image_raw', lambda data: None)
    finally:
        g.close()
