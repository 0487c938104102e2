"""Plant, camera and controller nodes in one test process (private rclpy Context).

The nodes are the real node classes; only the process boundary is gone. Parameters come
from the packages' default YAML files plus a scenario file plus per-test overrides, as the
launcher passes them.
"""
from __future__ import annotations

import time
from typing import Any, Callable

from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from ssm_camera.node import CameraNode
from ssm_common.spin import StopFlag
from ssm_controller.node import ControllerNode
from ssm_vehicle_sim.core.params import yaml_values
from ssm_bringup.graph import share_dir
from ssm_vehicle_sim.node import VehicleSimNode


NODE_CLASSES = {'vehicle_sim': VehicleSimNode, 'camera': CameraNode, 'controller': ControllerNode}
PACKAGES = {'vehicle_sim': 'ssm_vehicle_sim', 'camera': 'ssm_camera', 'controller': 'ssm_controller'}


def overrides_for(node: str, scenario: str | None, extra: dict[str, Any]) -> list[Parameter]:
    """Parameter overrides of ``node``: package defaults, scenario, then ``extra``."""
    values = yaml_values(share_dir(PACKAGES[node]) / 'config' / f'{node}.yaml', node)
    if scenario:
        values.update(yaml_values(share_dir('ssm_bringup') / 'config' / 'scenarios' / f'{scenario}.yaml', node))
    values.update(extra)
    out = []
    for name, value in values.items():
        if isinstance(value, tuple):
            value = list(value)
        if isinstance(value, list) and not value:
            out.append(Parameter(name, Parameter.Type.NOT_SET))  # what ROS makes of YAML's []
            continue
        out.append(Parameter(name, value=value))
    return out


class Graph:
    """The three nodes on one executor."""

    def __init__(self, context, nodes: dict[str, dict[str, Any]], scenario: str | None = None) -> None:
        self.stop = StopFlag()
        self.nodes = {}
        for name, extra in nodes.items():
            self.nodes[name] = NODE_CLASSES[name](context, self.stop,
                                                  parameter_overrides=overrides_for(name, scenario, extra))
        self.executor = SingleThreadedExecutor(context=context)
        for n in self.nodes.values():
            self.executor.add_node(n)

    def __getitem__(self, name: str):
        return self.nodes[name]

    def spin_until(self, done: Callable[[], bool], timeout: float, what: str) -> None:
        """Spin until ``done()``; fail the test after ``timeout`` wall seconds."""
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}')
            if self.stop.failure:
                raise AssertionError(f'a node failed: {self.stop.failure}')
            self.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.executor.shutdown()
        for n in self.nodes.values():
            n.destroy_node()
