"""ROS node ``recorder``: records /clock and the /ssm topics into a rosbag2 MCAP bag.

Thin node: declares ``RecorderParams``, subscribes with ``raw=True`` (serialized CDR, no
deserialisation) to each topic, hands the bytes to ``RecorderCore`` and publishes lockstep
progress (rosgraph_msgs/Clock, reliable) on ``progress_topic``. QoS: 1 kHz streams reliable
volatile keep-last ``STREAM_DEPTH``; latched topics reliable transient local depth 1.
SIGINT / SIGTERM (rclpy's signal handlers shut the context down) close the bag cleanly.
"""
from __future__ import annotations

import importlib
import sys

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from ssm_common import qos, stamps
from ssm_common.params import ParameterError
from ssm_common.ros_params import declare_params, exit_on_parameter_error
from ssm_tools.errors import BagError
from ssm_tools.recorder import RecorderCore, RecorderParams

FLUSH_TIMER_S = 0.1


def message_class(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Type``."""
    pkg, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


class RecorderNode(Node):
    """The recorder. ``close()`` finishes the bag (also called by ``main`` on shutdown)."""

    def __init__(self, *, context: Context | None = None, **kwargs) -> None:
        super().__init__('recorder', context=context, **kwargs)
        self.params: RecorderParams = declare_params(self, RecorderParams)
        self.core = RecorderCore(self.params)
        self._progress_pub = self.create_publisher(Clock, self.params.progress_topic,
                                                   qos.stream())
        self._progress_msg = Clock()
        for spec in self.core.specs.values():
            profile = qos.latched() if spec.latched else qos.stream()
            self.create_subscription(message_class(spec.msgtype), spec.name,
                                     self._callback(spec.name), profile, raw=True)
        self.create_timer(FLUSH_TIMER_S, self.core.tick)
        self.get_logger().info(f'recording {len(self.core.specs)} topics into '
                               f'{self.core.bag_dir}')

    def _callback(self, topic: str):
        on_message = self.core.on_message

        def cb(data: bytes) -> None:
            t = on_message(topic, data)
            if t is not None:
                stamps.to_msg(t, self._progress_msg.clock)
                self._progress_pub.publish(self._progress_msg)
        return cb

    def close(self) -> str:
        """Close the bag; return (and log) the per-topic summary."""
        text = self.core.close()
        print(text, flush=True)
        return text


def main(args: list[str] | None = None) -> None:
    """Console script ``recorder``."""
    rclpy.init(args=args)
    node = None
    try:
        try:
            node = RecorderNode()
        except ParameterError as exc:
            exit_on_parameter_error('recorder', exc)
        except BagError as exc:
            print(f'[recorder] cannot record: {exc}', file=sys.stderr)
            raise SystemExit(2) from None
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == '__main__':
    main(sys.argv)
