"""Another graph on the domain: the launcher's probe sees it, a node refuses to run in it."""
from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.node


def test_the_domain_probe_finds_a_node_of_another_graph(ros_context, ros_domain):
    from rclpy.node import Node

    from ssm_bringup import domains
    other = Node('camera', namespace='/', context=ros_context)
    try:
        assert domains.probe(ros_domain, ['camera', 'vehicle_sim'], seconds=3.0) == ['/camera']
        assert domains.probe(ros_domain, ['vehicle_sim'], seconds=0.5) == []
    finally:
        other.destroy_node()


def test_mocap_stops_when_a_second_graph_publishes_its_input(ros_context):
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from ssm_common import qos, spin
    from ssm_mocap.node import MocapNode

    stop = spin.StopFlag()
    mocap = MocapNode(context=ros_context, stop=stop)
    ours = Node('vehicle_sim', context=ros_context)
    theirs = Node('vehicle_sim', namespace='/other_run', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (mocap, ours, theirs):
        ex.add_node(n)
    try:
        ours.create_publisher(Odometry, '/ssm/vehicle/odom', qos.stream())
        end = time.monotonic() + 3.0
        while time.monotonic() < end:  # one publisher: the guard stays quiet
            ex.spin_once(timeout_sec=0.05)
        assert stop.failure is None
        theirs.create_publisher(Odometry, '/ssm/vehicle/odom', qos.stream())
        end = time.monotonic() + 10.0
        while stop.failure is None and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        assert stop.failure is not None
        assert '2 publishers on /ssm/vehicle/odom' in stop.failure
        assert '/other_run/vehicle_sim' in stop.failure and '--domain auto' in stop.failure
    finally:
        ex.shutdown()
        for n in (mocap, ours, theirs):
            n.destroy_node()
