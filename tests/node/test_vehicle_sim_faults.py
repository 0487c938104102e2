"""Node ``vehicle_sim`` in process (private Context): issue 7 "Node faults", "Bad messages"
and "Clock" for the plant.

* lockstep: a missing command or a silent follower makes the plant fail within
  ``sim.lockstep_timeout`` naming the missing topic (it never hangs);
* realtime: no controller at all, the plant carries on and counts the late commands;
* NaN / inf / missing joints / off-grid stamps in commands are refused and counted and the
  plant goes on with the good ones;
* nothing is published before the start gate opens (no stamp-0 message before the first step).
"""
from __future__ import annotations

import math

import pytest
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from faults_support import graph, matched, spin_for, spin_until
from ssm_common import named_values, qos, stamps
from ssm_vehicle_sim.node import COMMAND_TOPIC, VehicleSimNode

pytestmark = pytest.mark.node

PROGRESS = '/fault_test/progress'
BASE = ('-p', 'ros.wait_for_nodes:=[fault_driver]', '-p', f'ros.followers:=[{PROGRESS}]',
        '-p', 'ros.executor:=single_threaded')


def _command(t_ns: int, arm=0.0, steer=0.0, drive=1.0, names=('camera_arm', 'rear_steer', 'rear_drive')):
    msg = named_values.make(names)
    return named_values.fill(msg, t_ns, (arm, steer, drive)[:len(names)])


def test_lockstep_without_controller_fails_naming_the_command_topic():
    timeout = 0.6
    with graph(VehicleSimNode, *BASE, '-p', f'sim.lockstep_timeout:={timeout}') as (node, _d, ex, stop):
        waited = spin_until(ex, stop.event.is_set, 'the plant to give up', limit_s=15)
        assert stop.failure is not None
        assert 'lockstep stalled' in stop.failure and COMMAND_TOPIC in stop.failure, stop.failure
        assert 'sim.lockstep_timeout' in stop.failure
        assert node.plant.k == 1  # step 0 needs no command; step 1 waits for frame 0's
    # start-up (graph discovery) + timeout + the 0.25 s watchdog period
    assert waited < timeout + 5.0


def test_a_node_that_never_appears_fails_the_start_naming_it():
    """A graph that never completes (a node not started, another domain, lost discovery) ends
    after ros.start_timeout with the missing node's name, instead of waiting for ever."""
    with graph(VehicleSimNode, '-p', 'ros.wait_for_nodes:=[fault_driver, no_such_node]',
               '-p', f'ros.followers:=[{PROGRESS}]', '-p', 'ros.executor:=single_threaded',
               '-p', 'ros.start_timeout:=1.0') as (node, _d, ex, stop):
        spin_until(ex, stop.event.is_set, 'the plant to give up starting', limit_s=15)
        assert stop.failure is not None and 'ros.start_timeout' in stop.failure, stop.failure
        assert 'nodes not seen: no_such_node' in stop.failure and 'fault_driver' in stop.failure
        assert not node.started and node.plant.k == 0


def test_lockstep_with_a_silent_follower_fails_naming_it():
    with graph(VehicleSimNode, *BASE, '-p', 'sim.lockstep_timeout:=0.6',
               '-p', 'sim.follower_window_steps:=20') as (node, driver, ex, stop):
        pub = driver.create_publisher(JointState, COMMAND_TOPIC, qos.stream())
        # an ideal controller: answers every state at once (the follower never reports)
        driver.create_subscription(Clock, '/clock',
                                   lambda m: pub.publish(_command(stamps.from_msg(m.clock))),
                                   qos.stream())
        spin_until(ex, stop.event.is_set, 'the plant to give up', limit_s=20)
        assert stop.failure is not None and PROGRESS in stop.failure, stop.failure
        assert 15 <= node.plant.k <= 25, node.plant.k  # it ran up to the follower window


def test_realtime_without_controller_carries_on_and_counts_late_commands():
    with graph(VehicleSimNode, *BASE, '-p', 'sim.clock_mode:=realtime', '-p', 'sim.duration:=0.3',
               '-p', 'sim.lockstep_timeout:=0.5') as (node, _d, ex, stop):
        spin_until(ex, stop.event.is_set, 'the realtime run to end', limit_s=20)
        assert stop.failure is None, stop.failure
        assert node.finished and node.plant.k == 299
        # steps k = d .. 298 were integrated, each wanting a command that never came
        assert node.rt_late_steps == 299 - node.params.sim.control_latency_steps, node.rt_late_steps


BAD_COMMANDS = {
    'nan arm': dict(arm=math.nan),
    'inf steer': dict(steer=math.inf),
    '-inf drive': dict(drive=-math.inf),
    'drive out of range': dict(drive=1.5),
    'missing joint': dict(names=('camera_arm', 'rear_steer')),
}


def test_bad_commands_are_refused_counted_and_the_plant_goes_on():
    with graph(VehicleSimNode, *BASE, '-p', 'sim.lockstep_timeout:=20.0',
               '-p', 'sim.follower_window_steps:=999') as (node, driver, ex, stop):
        pub = driver.create_publisher(JointState, COMMAND_TOPIC, qos.stream())
        clocks: list[int] = []
        driver.create_subscription(Clock, '/clock', lambda m: clocks.append(stamps.from_msg(m.clock)),
                                   qos.stream())
        spin_until(ex, lambda: node.started and matched(pub), 'the plant to start')
        for kw in BAD_COMMANDS.values():
            pub.publish(_command(0, **kw))
        pub.publish(_command(500))  # off the 1 ms grid
        spin_until(ex, lambda: node.rejected_commands == len(BAD_COMMANDS) + 1, 'the rejections')
        assert node.plant.k == 1 and not stop.event.is_set()
        for j in range(5):  # good commands: the plant advances one step per command
            pub.publish(_command(j * 1_000_000, arm=0.01))
        spin_until(ex, lambda: node.plant.k == 6, 'the plant to advance on good commands')
        assert stop.failure is None
        assert node.rejected_commands == len(BAD_COMMANDS) + 1
        spin_until(ex, lambda: len(clocks) >= 7, 'the clock')
        assert clocks == [k * 1_000_000 for k in range(7)]


def test_nothing_is_published_before_the_start_gate_opens():
    # the plant waits for a node that never comes: no /clock, no odometry, no stamp 0
    with graph(VehicleSimNode, '-p', 'ros.wait_for_nodes:=[never_started]',
               '-p', f'ros.followers:=[{PROGRESS}]') as (node, driver, ex, stop):
        got: list[str] = []
        subs = [driver.create_subscription(Clock, '/clock', lambda m: got.append('clock'), qos.stream()),
                driver.create_subscription(Odometry, '/ssm/vehicle/odom', lambda m: got.append('odom'),
                                           qos.stream())]
        spin_until(ex, lambda: matched(*subs), 'discovery')
        spin_for(ex, 1.0)
        assert not node.started and got == []


def test_command_front_steer_is_optional_and_read_by_name():
    """The command's front_steer target reaches the plant's Command; a command without it
    (recorded before the front servo existed) means 0; a non-finite one is refused."""
    from ssm_common import raw_cdr
    from ssm_vehicle_sim.core.errors import CommandError
    from ssm_vehicle_sim.node import command_from_cdr
    writer = raw_cdr.JointStateWriter(('camera_arm', 'rear_steer', 'rear_drive', 'front_steer'))
    t, cmd = command_from_cdr(writer.pack(3_000_000, (0.1, -0.05, 1.0, 0.05)))
    assert (t, cmd.arm_target, cmd.steer_target, cmd.drive, cmd.front_target) == (
        3_000_000, 0.1, -0.05, 1.0, 0.05)
    old = raw_cdr.JointStateWriter(('rear_steer', 'camera_arm', 'rear_drive'))
    _, cmd = command_from_cdr(old.pack(0, (-0.05, 0.1, 1.0)))
    assert (cmd.arm_target, cmd.steer_target, cmd.front_target) == (0.1, -0.05, 0.0)
    with pytest.raises(CommandError, match='front_target'):
        command_from_cdr(writer.pack(0, (0.1, -0.05, 1.0, float('nan'))))
