"""Node ``mocap``: the ProReflex emulation on the ROS graph.

Subscribes ``/ssm/vehicle/odom`` (nav_msgs/Odometry, 1 kHz, CG pose in frame course, twist
in base_link) and publishes ``/ssm/mocap/markers`` (geometry_msgs/PoseArray at 240 Hz of sim
time, frame mocap, poses[0] front marker, poses[1] rear, identity orientation, [m], NaN when
lost) and ``/ssm/mocap/progress`` (rosgraph_msgs/Clock, every 10 accepted states: the newest
state stamp fully processed, for the plant's lockstep). Time comes only from the odometry
stamps; nothing is published before the first state. Bad states (NaN/inf, stamps not
increasing) are counted, logged at most once per second and skipped.

All modelling lives in :mod:`ssm_mocap.core`; this module declares parameters, converts
messages and calls the core.
"""
from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from ssm_common import graph_guard, odom_cdr, qos, raw_cdr, spin
from ssm_common.planar import body_to_course, yaw_from_quaternion
from ssm_common.ros_params import declare_params
from ssm_mocap.core import (ExportError, MarkerSample, MocapEmulator, MocapParams,
                            NonFiniteStateError, StampOrderError, TsvExporter)

NODE_NAME = 'mocap'
ODOM_TOPIC = '/ssm/vehicle/odom'
MARKERS_TOPIC = '/ssm/mocap/markers'
PROGRESS_TOPIC = '/ssm/mocap/progress'
FRAME_ID = 'mocap'
#: Wall-clock period of the progress flush when states stop arriving [s].
PROGRESS_FLUSH_S = 0.02
#: Accepted states between two progress messages.
PROGRESS_EVERY = 10



def _raise_failure(message: str) -> None:
    """The failure path of a node built without a stop flag (in-process tests)."""
    raise spin.NodeFailure(message)

class MocapNode(Node):
    """Feeds each odometry message to a :class:`MocapEmulator` and publishes its samples.

    Attributes:
        params: the validated :class:`MocapParams`.
        emulator: the core (its counters: samples, occluded, out_of_volume).
        rejected: odometry messages refused (non-finite values, stamps not increasing).
    """

    def __init__(self, *, context: Context | None = None, stop: spin.StopFlag | None = None,
                 **node_kwargs: Any) -> None:
        """Raises ParameterError (bad parameter) or NodeFailure (export file not writable).

        ``stop`` (from ``ssm_common.spin.run``) ends the process with exit code 1 when the
        export file fails during the run; without it the ExportError propagates.
        """
        super().__init__(NODE_NAME, context=context, **node_kwargs)
        self.params: MocapParams = declare_params(self, MocapParams)
        self.emulator = MocapEmulator(self.params)
        self.rejected = 0
        self._stop = stop
        self._accepted = 0
        try:
            self._exporter = (TsvExporter(self.params.export_path, self.params.sample_rate)
                              if self.params.export_path else None)
        except ExportError as exc:
            raise spin.NodeFailure(str(exc)) from exc
        self._markers = raw_cdr.PoseArrayWriter(FRAME_ID, 2)  # serialized, identity orientation
        self._progress = raw_cdr.ClockWriter()
        self._markers_pub = self.create_publisher(PoseArray, MARKERS_TOPIC, qos.stream())
        self._progress_pub = self.create_publisher(Clock, PROGRESS_TOPIC, qos.stream(depth=10))
        self._sub = self.create_subscription(Odometry, ODOM_TOPIC, self._on_odom, qos.stream(),
                                             raw=True)  # decoded by odom_cdr: ~40 us less
        graph_guard.guard(self, (ODOM_TOPIC,), stop.fail if stop else _raise_failure)
        self._last_accepted_ns = -1
        self._reported_ns = -1
        # progress also on a wall-clock timer, so the plant sees the last steps of a run
        self.create_timer(PROGRESS_FLUSH_S, self._flush_progress)
        self.get_logger().info(
            f'ProReflex emulation at {self.params.sample_rate} Hz, markers front '
            f'+{self.params.vehicle.l_f} m / rear -{self.params.vehicle.l_r} m, error sigma '
            f'{self.params.noise_sigma * 1e3:.4f} mm within +-{self.params.noise_limit * 1e3:.3f} mm, '
            f'seed {self.params.seed}, export {self.params.export_path or "off"}')

    def _on_odom(self, data: bytes) -> None:
        """One serialized odometry message (raw subscription; see ``ssm_common.odom_cdr``)."""
        try:
            t_ns, (x, y, _z, qx, qy, qz, qw), twist = odom_cdr.read(data)
            theta = yaw_from_quaternion(qx, qy, qz, qw)
            vx, vy = body_to_course(theta, twist[0], twist[1])
            samples = self.emulator.feed(t_ns, x, y, theta, vx, vy, twist[5])
        except (NonFiniteStateError, StampOrderError, odom_cdr.OdomDecodeError) as exc:
            self.rejected += 1
            self.get_logger().warning(f'odometry message refused ({self.rejected} so far): {exc}',
                                      throttle_duration_sec=1.0)
            return
        for sample in samples:
            self._publish(sample)
        self._accepted += 1
        self._last_accepted_ns = t_ns
        if self._accepted % PROGRESS_EVERY == 0:
            self._flush_progress()

    def _flush_progress(self) -> None:
        """Publish the newest fully processed state stamp, if it moved since the last report."""
        if self._last_accepted_ns > self._reported_ns:
            self._reported_ns = self._last_accepted_ns
            self._progress_pub.publish(self._progress.pack(self._reported_ns))

    def _publish(self, sample: MarkerSample) -> None:
        self._markers_pub.publish(self._markers.pack(sample.t_ns, sample.positions.tolist()))
        if self._exporter is not None:
            try:
                self._exporter.write(sample)
            except ExportError as exc:
                self._exporter = None
                if self._stop is None:
                    raise
                self._stop.fail(str(exc))

    def close(self) -> None:
        """Finish the export file and log the counters (call once, before destroy_node)."""
        e = self.emulator
        self.get_logger().info(
            f'{e.samples} samples; lost front/rear: occluded {e.occluded[0]}/{e.occluded[1]}, '
            f'out of volume {e.out_of_volume[0]}/{e.out_of_volume[1]}; '
            f'{self.rejected} odometry messages refused')
        if self._exporter is not None:
            self._exporter.close()


def main(args: list[str] | None = None) -> None:
    """Console script ``mocap``: exit 0 on SIGINT/SIGTERM, 1 on a failure, 2 on a bad parameter."""
    sys.exit(spin.run(lambda context, stop: MocapNode(context=context, stop=stop),
                      name=NODE_NAME, args=args, executor=lambda node: node.params.executor))


if __name__ == '__main__':
    main()
