"""Node ``controller``: the SSM controller of the robot. Depends on nothing simulated.

Inputs: ``/ssm/camera/image_raw`` (mono8), ``/ssm/vehicle/joint_states`` (encoder angles
``camera_arm`` and ``rear_steer``), ``/ssm/camera/camera_info`` (intrinsics; the
parameters ``focal_px``/``cx``/``cy`` serve until it arrives). With ``inputs.sync: exact``
each frame is paired with the joint state of the same stamp (lockstep simulation); with
``latest`` the newest joint state is used (a real robot, whose encoder and camera clocks
differ).

Outputs, per frame: ``/ssm/controller/command`` (JointState: ``camera_arm``, ``rear_steer``
and ``front_steer`` position targets [rad], ``rear_drive`` drive fraction 0..1, stamped with
the frame's stamp); every ``log_period`` of frame stamps ``/ssm/controller/log`` (named
scalars, as the robot's H8S stores them); on change ``/ssm/controller/state``
(``tracking`` / ``lost``, transient local). Bad frames and states are refused, counted and
logged at most once per second.
"""
from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import String

from ssm_common import graph_guard, named_values, qos, raw_cdr, spin
from ssm_common.pairing import StampPairer
from ssm_common.ros_params import declare_params, watch_params
from ssm_common.topics import COMMAND_NAMES
from ssm_controller.core.errors import ControllerError, ImageError
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams, InputParams
from ssm_controller.core.record import LOG_FIELDS

COMMAND_JOINTS = COMMAND_NAMES  # camera_arm, rear_steer, rear_drive, front_steer


def image_array(msg: Image | raw_cdr.ImageData) -> np.ndarray:
    """The pixels of a mono8 ``sensor_msgs/Image`` (message or decoded CDR) as an
    (height, width) uint8 view.

    Raises:
        ImageError: wrong encoding, or data shorter than ``height * step``.
    """
    if msg.encoding != 'mono8':
        raise ImageError(f'image encoding {msg.encoding!r} is not mono8 (the detector needs 8-bit grey)')
    h, w, step = msg.height, msg.width, msg.step
    if h == 0 or w == 0 or step < w or len(msg.data) < h * step:
        raise ImageError(f'image {w}x{h} with step {step} carries {len(msg.data)} bytes; '
                         f'expected at least {h * step}')
    flat = np.frombuffer(msg.data, dtype=np.uint8, count=h * step)
    return flat.reshape(h, step)[:, :w]


def joint_positions(msg: JointState | raw_cdr.JointStateData) -> tuple[float, float] | None:
    """(camera_arm, rear_steer) measured positions [rad], or None if one is missing."""
    return named_values.pick(msg, ('camera_arm', 'rear_steer'))  # type: ignore[return-value]


def input_qos(p: InputParams) -> QoSProfile:
    """Subscription QoS of the inputs, from the ``inputs.*`` parameters."""
    profile = qos.stream(p.depth)
    profile.reliability = (ReliabilityPolicy.RELIABLE if p.reliability == 'reliable'
                           else ReliabilityPolicy.BEST_EFFORT)
    profile.durability = (DurabilityPolicy.TRANSIENT_LOCAL if p.durability == 'transient_local'
                          else DurabilityPolicy.VOLATILE)
    return profile


class ControllerNode(Node):
    """ROS wrapper of ``ssm_controller.core.law.SsmController``."""

    def __init__(self, context, stop: spin.StopFlag, **node_kwargs) -> None:
        super().__init__('controller', context=context, **node_kwargs)
        self.stop = stop
        self.params: ControllerParams = declare_params(self, ControllerParams)
        p = self.params
        self.core = SsmController(p)
        self.rejected = 0
        self._pairs: StampPairer[raw_cdr.ImageData, tuple[float, float]] = StampPairer()
        self._latest_joints: tuple[float, float] | None = None
        #: sync latest: the newest frame that came before the first joint state
        self._waiting_frame: tuple[int, raw_cdr.ImageData] | None = None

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
        self._cmd = raw_cdr.JointStateWriter(COMMAND_JOINTS)
        self._log = raw_cdr.JointStateWriter(LOG_FIELDS)
        # the first frame reports the first state; publishing one here as well would make the
        # count in a bag depend on whether the recorder joined before or after it
        watch_params(self, lambda: self.params, self._apply_params)

    def _apply_params(self, new: ControllerParams) -> None:
        self.core.set_params(new)
        self.params = new

    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f'refused input ({self.rejected} so far): {why}',
                                  throttle_duration_sec=1.0)

    # --- inputs -----------------------------------------------------------------------
    def _on_info(self, msg: CameraInfo) -> None:
        try:
            self.core.set_intrinsics(Intrinsics.from_k(list(msg.k), msg.width, msg.height))
        except ControllerError as exc:
            self._reject(f'camera_info: {exc}')

    def _on_joints(self, data: bytes) -> None:
        try:
            msg = raw_cdr.read_joint_state(data)
        except raw_cdr.CdrDecodeError as exc:
            self._reject(str(exc))
            return
        angles = joint_positions(msg)
        if angles is None:
            self._reject('joint_states lacks camera_arm or rear_steer')
            return
        if self.params.inputs.sync == 'latest':
            self._latest_joints = angles
            if self._waiting_frame is not None:  # the newest frame came before any joint state
                t_ns, frame = self._waiting_frame
                self._waiting_frame = None
                self._control(t_ns, frame, angles)
            return
        pair = self._pairs.add_b(msg.t_ns, angles)
        if pair is not None:
            self._control(*pair)

    def _on_image(self, data: bytes) -> None:
        try:
            msg = raw_cdr.read_image(data)
        except raw_cdr.CdrDecodeError as exc:
            self._reject(str(exc))
            return
        t_ns = msg.t_ns
        if self.params.inputs.sync == 'latest':
            if self._latest_joints is not None:
                self._control(t_ns, msg, self._latest_joints)
            else:  # answered when the first joint state comes (a lockstep plant waits for it)
                self._waiting_frame = (t_ns, msg)
            return
        last = self._pairs.last_paired
        if last is not None and t_ns <= last:
            self._reject(f'frame stamp {t_ns} ns is not newer than the last frame ({last} ns): '
                         'clock went backwards or a frame repeated')
            return
        pair = self._pairs.add_a(t_ns, msg)
        if pair is not None:
            self._control(*pair)

    # --- control ----------------------------------------------------------------------
    def _control(self, t_ns: int, msg: raw_cdr.ImageData, angles: tuple[float, float]) -> None:
        try:
            out = self.core.on_frame(t_ns, image_array(msg), angles[0], angles[1])
        except ControllerError as exc:
            self._reject(str(exc))
            return
        c = out.command
        self.pub_cmd.publish(self._cmd.pack(t_ns, (c.arm_target, c.steer_target, c.drive,
                                                   c.front_target)))
        if out.log is not None:
            self.pub_log.publish(self._log.pack(t_ns, out.log.values()))
        if out.state is not None:
            self._publish_state(out.state)
            self.get_logger().info(f'tape {out.state} at t = {t_ns / 1e9:.3f} s')

    def _publish_state(self, state) -> None:
        self.pub_state.publish(String(data=str(getattr(state, 'value', state))))


def main(args=None) -> None:
    """Console script ``controller``."""
    sys.exit(spin.run(ControllerNode, name='controller', args=args,
                      executor=lambda node: node.params.inputs.executor))
