"""Node tier: the real plant, camera and controller nodes on one executor (private Context).

Checks what needs the nodes but not separate processes: lockstep never advances past a
missing command, identical inputs give identical odometry bytes, and the tape-lost stop and
resume through a run-time change of the camera's tape gaps.
"""
from __future__ import annotations

import pytest
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from inprocess_graph import Graph
from ssm_common import qos

pytestmark = pytest.mark.node

ALONE = {'ros.wait_for_nodes': ['camera', 'controller'], 'ros.followers': []}


def test_lockstep_does_not_advance_past_a_missing_command(ros_context):
    g = Graph(ros_context, {'vehicle_sim': {'ros.wait_for_nodes': ['camera'], 'ros.followers': [],
                                            'sim.lockstep_timeout': 30.0},
                            'camera': {}}, scenario='low_speed')
    try:
        plant = g['vehicle_sim']
        g.spin_until(lambda: plant.started, 20, 'the plant to start')
        # latency 1: step 0 runs on the initial targets, step 1 needs the command for frame 0
        g.spin_until(lambda: plant.plant.k >= 1, 20, 'step 0 on the initial targets')
        g.spin_for(1.0)  # the stated window in which nothing may advance (timeout is 30 s)
        assert plant.plant.k == 1
        helper = ros_context and plant.create_publisher(JointState, '/ssm/controller/command', qos.stream())
        cmd = JointState()
        cmd.name = ['camera_arm', 'rear_steer', 'rear_drive']
        cmd.position = [0.0, 0.0, 1.0]
        helper.publish(cmd)  # answers frame 0 (stamp 0)
        g.spin_until(lambda: plant.plant.k == 2, 10, 'step 1 after the command for frame 0')
        g.spin_for(0.5)
        assert plant.plant.k == 2  # and waits again, for frame 1's command
    finally:
        g.close()


def _closed_loop_odometry(ros_context, steps: int) -> list[bytes]:
    g = Graph(ros_context, {'vehicle_sim': {**ALONE, 'sim.duration': steps / 1000.0},
                            'camera': {}, 'controller': {}}, scenario='high_speed')
    got: list[bytes] = []
    plant = g['vehicle_sim']
    plant.create_subscription(Odometry, '/ssm/vehicle/odom', lambda m: got.append(serialize_message(m)),
                              qos.stream())
    try:
        g.spin_until(lambda: len(got) >= steps and g.stop.event.is_set(), 120, f'{steps} states')
    finally:
        g.close()
    return got


@pytest.mark.slow
def test_same_inputs_give_identical_odometry_bytes(ros_context):
    first = _closed_loop_odometry(ros_context, 400)
    second = _closed_loop_odometry(ros_context, 400)
    assert len(first) == len(second) == 400
    assert first == second
    assert first[0] != first[-1]  # it moved


@pytest.mark.slow
def test_covered_tape_stops_the_vehicle_and_uncovering_resumes(ros_context):
    gap = [0.35, 0.75]  # from 0.35 m after A to just past the first curve's entry
    g = Graph(ros_context, {'vehicle_sim': {**ALONE},
                            'camera': {'course.tape_gaps': gap}, 'controller': {}}, scenario='low_speed')
    states: list[str] = []
    speed = {'v': 1.0}
    plant = g['vehicle_sim']
    plant.create_subscription(String, '/ssm/controller/state', lambda m: states.append(m.data), qos.latched())

    def on_odom(m):
        speed['v'] = abs(m.twist.twist.linear.x)
    plant.create_subscription(Odometry, '/ssm/vehicle/odom', on_odom, qos.stream())
    try:
        # the wall-clock limits only catch a hang: one executor runs ~20 steps per wall
        # second at load 19 on 2 cores, and the stop came 6.5 sim s in (measured)
        g.spin_until(lambda: 'lost' in states, 600, 'the controller to report the tape lost')
        g.spin_until(lambda: speed['v'] < 0.005, 600, 'the vehicle to stop')
        stopped_at = plant.plant.output()
        g.spin_for(0.5)
        assert abs(plant.plant.output().x - stopped_at.x) < 1e-3  # it stays put while lost
        assert states[-1] == 'lost'
        result = g['camera'].set_parameters([Parameter('course.tape_gaps', Parameter.Type.DOUBLE_ARRAY, [])])
        assert result[0].successful, result[0].reason
        g.spin_until(lambda: states[-1] == 'tracking', 600, 'tracking again after uncovering')
        g.spin_until(lambda: speed['v'] > 0.3, 600, 'the vehicle to drive again')
    finally:
        g.close()
    assert stopped_at.drive_enabled == 0


def test_plant_refuses_run_time_parameter_changes(ros_context):
    g = Graph(ros_context, {'vehicle_sim': {**ALONE}}, scenario='low_speed')
    try:
        res = g['vehicle_sim'].set_parameters([Parameter('course.tape_gaps', Parameter.Type.DOUBLE_ARRAY, [1.0, 1.1])])
        assert not res[0].successful and 'camera' in res[0].reason
        res = g['vehicle_sim'].set_parameters([Parameter('vehicle.mass', value=2.0)])
        assert not res[0].successful and 'read-only' in res[0].reason
    finally:
        g.close()
