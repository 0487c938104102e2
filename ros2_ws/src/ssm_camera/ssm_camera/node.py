"""Node ``camera``: one 128 x 128 mono8 frame per plant state (1 kHz of sim time).

Pairs ``/ssm/vehicle/odom`` (CG pose) with ``/ssm/vehicle/joint_states`` (encoder-measured
arm angle) by their identical stamps, renders the frame with ``ssm_camera.core`` and
publishes it stamped with the exposure time (the state's stamp) on
``/ssm/camera/image_raw``; ``/ssm/camera/camera_info`` (transient local) carries the
intrinsics. States that are non-finite, off the 1 ms grid or older than the last frame are
refused, counted and logged at most once per second; the node keeps running.
"""
from __future__ import annotations

import math
import sys

from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image, JointState

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.errors import CameraError
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_common import graph_guard, jit, odom_cdr, qos, raw_cdr, spin
from ssm_common.pairing import StampPairer
from ssm_common.planar import yaw_from_quaternion
from ssm_common.ros_params import declare_params, watch_params


def camera_info(model: CameraModel, frame_id: str) -> CameraInfo:
    """CameraInfo with the model's intrinsics (plumb_bob, no distortion)."""
    k = model.intrinsics
    info = CameraInfo()
    info.header.frame_id = frame_id
    info.width, info.height = k.width, k.height
    info.distortion_model = 'plumb_bob'
    info.d = [0.0] * 5
    info.k = k.k_row_major()
    info.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    info.p = k.p_row_major()
    return info


class CameraNode(Node):
    """ROS wrapper of ``ssm_camera.core.render.Renderer``."""

    def __init__(self, context, stop: spin.StopFlag, **node_kwargs) -> None:
        super().__init__('camera', context=context, **node_kwargs)
        # the hot loop compiled only with SSM_JIT=1: a run of a few laps pays more for numba's
        # start-up than it saves (ssm_common.jit)
        jit.activate(default=False)
        self.stop = stop
        self.params: CameraParams = declare_params(self, CameraParams)
        self.model = CameraModel(self.params)
        self.renderer = Renderer(self.params.course.build(), self.model)
        self.rejected = 0
        self.frames = 0
        self._pairs: StampPairer[tuple[float, ...], float] = StampPairer()
        self._arm_index: int | None = None

        stream = qos.stream()
        self.pub_image = self.create_publisher(Image, '/ssm/camera/image_raw', stream)
        self.pub_info = self.create_publisher(CameraInfo, '/ssm/camera/camera_info', qos.latched())
        # inputs and the image are serialized CDR (ssm_common.odom_cdr, raw_cdr): no rclpy
        # message conversion at 1 kHz
        inputs = qos.stream(self.params.input_depth)
        self.create_subscription(Odometry, '/ssm/vehicle/odom', self._on_odom, inputs, raw=True)
        self.create_subscription(JointState, '/ssm/vehicle/joint_states', self._on_joints, inputs,
                                 raw=True)
        graph_guard.guard(self, ('/ssm/vehicle/odom', '/ssm/vehicle/joint_states'), stop.fail)
        height, width = self.renderer.shape
        self._image = raw_cdr.ImageWriter(self.params.frame_id, height, width, 'mono8')
        self._info = camera_info(self.model, self.params.frame_id)
        self.pub_info.publish(self._info)  # latched: stamp 0 means "valid from the start"
        watch_params(self, lambda: self.params, self._apply_params)

    def _apply_params(self, new: CameraParams) -> None:
        """Run-time change (the course's tape gaps): the next frame uses the new course."""
        self.renderer = Renderer(new.course.build(), self.model)
        self.params = new
        self.get_logger().info(f'tape gaps now {list(new.course.tape_gaps)} m')

    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f'refused input ({self.rejected} so far): {why}',
                                  throttle_duration_sec=1.0)

    def _on_odom(self, data: bytes) -> None:
        try:
            t_ns, pose, _twist = odom_cdr.read(data)
        except odom_cdr.OdomDecodeError as exc:
            self._reject(str(exc))
            return
        self._offer(t_ns, pose, True)

    def _on_joints(self, data: bytes) -> None:
        try:
            joints = raw_cdr.read_joint_state(data)
        except raw_cdr.CdrDecodeError as exc:
            self._reject(str(exc))
            return
        arm = self._arm_angle(joints)
        if arm is None:
            self._reject('joint_states has no camera_arm position')
            return
        self._offer(joints.t_ns, arm, False)

    def _offer(self, t_ns: int, item, is_odom: bool) -> None:
        last = self._pairs.last_paired
        if last is not None and t_ns <= last:
            self._reject(f'state stamp {t_ns} ns is not newer than the last frame at {last} ns '
                         '(clock went backwards?)')
            return
        pair = self._pairs.add_a(t_ns, item) if is_odom else self._pairs.add_b(t_ns, item)
        if pair is not None:
            self._render(*pair)

    def _arm_angle(self, joints: raw_cdr.JointStateData) -> float | None:
        i = self._arm_index
        if i is None or i >= len(joints.name) or joints.name[i] != 'camera_arm':
            try:
                i = self._arm_index = joints.name.index('camera_arm')
            except ValueError:
                return None
        return joints.position[i] if i < len(joints.position) else None

    def _render(self, t_ns: int, pose: tuple[float, ...], arm: float) -> None:
        """``pose``: (x, y, z, qx, qy, qz, qw) of the odometry (``odom_cdr.read``); ``arm`` [rad]."""
        x, y, _z, qx, qy, qz, qw = pose
        theta = yaw_from_quaternion(qx, qy, qz, qw)
        if not all(map(math.isfinite, (x, y, theta, arm))):
            self._reject(f'non-finite pose or arm angle at {t_ns} ns')
            return
        try:
            frame = self.renderer.render(x, y, theta, arm, stamp_ns=t_ns)
        except (CameraError, ArithmeticError, ValueError) as exc:  # e.g. an absurd arm angle
            self._reject(f'cannot render the state at {t_ns} ns: {exc}')
            return
        self.pub_image.publish(self._image.pack(t_ns, frame.tobytes()))
        self.frames += 1


def main(args=None) -> None:
    """Console script ``camera``."""
    sys.exit(spin.run(CameraNode, name='camera', args=args))
