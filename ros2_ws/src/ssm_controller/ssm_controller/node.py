"""Node ``controller``: the SSM controller of the robot. Depends on nothing simulated.

Inputs: ``/ssm/camera/image_raw`` (mono8), ``/ssm/vehicle/joint_states`` (encoder angles
``camera_arm`` and ``rear_steer``), ``/ssm/camera/camera_info`` (intrinsics; the
parameters ``focal_px``/``cx``/``cy`` serve until it arrives). With ``inputs.sync: exact``
each frame is paired with the joint state of the same stamp (lockstep simulation); with
``latest`` the newest joint state is used (a real robot, whose encoder and camera clocks
differ). The decoding, pairing, control law and packing are ``core.session.ControllerSession``
(shared with ``scripts/replay``); this node converts nothing itself: raw subscriptions in,
serialized messages out.

Outputs, per frame: ``/ssm/controller/command`` (JointState: ``camera_arm``, ``rear_steer``
and ``front_steer`` position targets [rad], ``rear_drive`` drive fraction 0..1, stamped with
the frame's stamp); every ``log_period`` of frame stamps ``/ssm/controller/log`` (named
scalars, as the robot's H8S stores them); on change ``/ssm/controller/state``
(``tracking`` / ``lost``, transient local). Bad frames and states are refused, counted and
logged at most once per second.
"""
from __future__ import annotations

import sys

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import String

from ssm_common import graph_guard, jit, qos, spin
from ssm_common.ros_params import declare_params, watch_params
from ssm_controller.core.params import ControllerParams, InputParams
from ssm_controller.core.session import Answer, ControllerSession


def input_qos(p: InputParams) -> QoSProfile:
    """Subscription QoS of the inputs, from the ``inputs.*`` parameters."""
    profile = qos.stream(p.depth)
    profile.reliability = (ReliabilityPolicy.RELIABLE if p.reliability == 'reliable'
                           else ReliabilityPolicy.BEST_EFFORT)
    profile.durability = (DurabilityPolicy.TRANSIENT_LOCAL if p.durability == 'transient_local'
                          else DurabilityPolicy.VOLATILE)
    return profile


class ControllerNode(Node):
    """ROS wrapper of ``ssm_controller.core.session.ControllerSession``."""

    def __init__(self, context, stop: spin.StopFlag, **node_kwargs) -> None:
        super().__init__('controller', context=context, **node_kwargs)
        # the hot loop compiled only with SSM_JIT=1: a run of a few laps pays more for numba's
        # start-up than it saves (ssm_common.jit)
        jit.activate(default=False)
        self.stop = stop
        self.params: ControllerParams = declare_params(self, ControllerParams)
        p = self.params
        self.rejected = 0
        self.session = ControllerSession(p, self._reject)

        inputs = input_qos(p.inputs)
        # raw: frames, joint states and commands are serialized CDR (ssm_common.raw_cdr), which
        # saves rclpy's message conversion at 1 kHz; any standard publisher is understood
        self.create_subscription(Image, '/ssm/camera/image_raw', self._on_image, inputs, raw=True)
        self.create_subscription(JointState, '/ssm/vehicle/joint_states', self._on_joints, inputs,
                                 raw=True)
        info_qos = qos.latched()
        info_qos.reliability, info_qos.durability = inputs.reliability, inputs.durability
        self.create_subscription(CameraInfo, '/ssm/camera/camera_info', self._on_info, info_qos)
        graph_guard.guard(self, ('/ssm/camera/image_raw', '/ssm/vehicle/joint_states'), stop.fail)
        self.pub_cmd = self.create_publisher(JointState, '/ssm/controller/command', qos.stream())
        self.pub_log = self.create_publisher(JointState, '/ssm/controller/log', qos.stream())
        self.pub_state = self.create_publisher(String, '/ssm/controller/state', qos.latched())
        # the first frame reports the first state; publishing one here as well would make the
        # count in a bag depend on whether the recorder joined before or after it
        watch_params(self, lambda: self.params, self._apply_params)

    def _apply_params(self, new: ControllerParams) -> None:
        self.session.set_params(new)
        self.params = new

    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f'refused input ({self.rejected} so far): {why}',
                                  throttle_duration_sec=1.0)

    def _on_info(self, msg: CameraInfo) -> None:
        self.session.on_info(list(msg.k), msg.width, msg.height)

    def _on_joints(self, data: bytes) -> None:
        self._publish(self.session.on_joints(data))

    def _on_image(self, data: bytes) -> None:
        self._publish(self.session.on_image(data))

    def _publish(self, answer: Answer | None) -> None:
        if answer is None:
            return
        self.pub_cmd.publish(answer.command)
        if answer.log is not None:
            self.pub_log.publish(answer.log)
        if answer.state is not None:
            self.pub_state.publish(String(data=answer.state))
            self.get_logger().info(f'tape {answer.state} at t = {answer.t_ns / 1e9:.3f} s')


def main(args=None) -> None:
    """Console script ``controller``."""
    sys.exit(spin.run(ControllerNode, name='controller', args=args,
                      executor=lambda node: node.params.inputs.executor))
