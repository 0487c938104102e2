"""The controller's input handling, without ROS: serialized frames and joint states in,
serialized commands and logs out.

``ControllerSession`` is what the ``controller`` node's callbacks and ``scripts/replay`` (the
controller open loop on a bag) both run, so that a replay with the recorded parameters gives
the recorded commands byte for byte: it decodes the CDR of ``/ssm/camera/image_raw`` and
``/ssm/vehicle/joint_states`` (``ssm_common.raw_cdr``), pairs each frame with a joint state,
runs ``SsmController.on_frame`` on the pair, and packs the command and log as the node
publishes them.

Pairing, by the ``inputs.sync`` parameter:

* ``exact`` (lockstep simulation): a frame goes with the joint state of the same stamp,
  whichever of the two comes first (``ssm_common.pairing.StampPairer``); a frame not newer
  than the last paired one is refused (a clock that went backwards, a repeated frame).
* ``latest`` (a real robot, whose encoder and camera clocks differ): a frame goes with the
  newest joint state; a frame that comes before the first joint state is kept (the newest
  such) and answered when that joint state comes, so a lockstep plant, which waits for the
  answer to its first frame, is not left waiting.

Bad input (undecodable bytes, a joint state without ``camera_arm`` or ``rear_steer``, an image
that is not mono8, a core refusal) is passed to ``on_reject`` with the reason and dropped.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, TypeVar

import numpy as np

from ssm_common import raw_cdr
from ssm_common.pairing import StampPairer
from ssm_common.topics import COMMAND_NAMES
from ssm_controller.core.errors import ControllerError, ImageError
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.record import LOG_FIELDS

Angles = tuple[float, float]
"""(camera_arm, rear_steer) measured positions [rad]."""
T = TypeVar('T')  # a decoded message


def image_array(msg: raw_cdr.ImageData) -> np.ndarray:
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


def joint_positions(msg: raw_cdr.JointStateData) -> Angles | None:
    """(camera_arm, rear_steer) measured positions [rad], or None if one is missing."""
    values = dict(zip(msg.name, msg.position))
    try:
        return values['camera_arm'], values['rear_steer']
    except KeyError:
        return None


@dataclass(frozen=True)
class Answer:
    """What the controller publishes for one frame.

    Attributes:
        t_ns: the frame's stamp, the stamp of everything below [ns].
        command: serialized ``sensor_msgs/JointState`` of ``/ssm/controller/command``.
        log: serialized ``/ssm/controller/log`` message, or None (not a log frame).
        state: ``tracking`` / ``lost`` when the tape state changed, else None.
    """

    t_ns: int
    command: bytes
    log: bytes | None
    state: str | None


class ControllerSession:
    """Decode, pair, control, pack (see the module docstring).

    Args:
        params: the controller's parameters (``inputs.sync`` chooses the pairing).
        on_reject: called with the reason of every input that is refused.
    """

    def __init__(self, params: ControllerParams, on_reject: Callable[[str], None]) -> None:
        self.params = params
        self.core = SsmController(params)
        self._reject = on_reject
        self._pairs: StampPairer[raw_cdr.ImageData, Angles] = StampPairer()
        self._latest_joints: Angles | None = None
        self._waiting_frame: tuple[int, raw_cdr.ImageData] | None = None
        self._cmd = raw_cdr.JointStateWriter(COMMAND_NAMES)
        self._log = raw_cdr.JointStateWriter(LOG_FIELDS)

    def set_params(self, new: ControllerParams) -> None:
        """New parameters from the next frame on (the pairing state is kept)."""
        self.core.set_params(new)
        self.params = new

    def on_info(self, k: list[float], width: int, height: int) -> None:
        """A camera_info's intrinsics (``K`` row-major, image size [px])."""
        try:
            self.core.set_intrinsics(Intrinsics.from_k(list(k), width, height))
        except ControllerError as exc:
            self._reject(f'camera_info: {exc}')

    def on_joints(self, data: bytes) -> Answer | None:
        """A serialized joint state; the answer to a frame it completes, if any."""
        msg = self._decode(raw_cdr.read_joint_state, data)
        if msg is None:
            return None
        angles = joint_positions(msg)
        if angles is None:
            self._reject('joint_states lacks camera_arm or rear_steer')
            return None
        if self.params.inputs.sync == 'latest':
            self._latest_joints = angles
            if self._waiting_frame is None:
                return None
            t_ns, frame = self._waiting_frame  # the newest frame came before any joint state
            self._waiting_frame = None
            return self._control(t_ns, frame, angles)
        pair = self._pairs.add_b(msg.t_ns, angles)
        return None if pair is None else self._control(*pair)

    def on_image(self, data: bytes) -> Answer | None:
        """A serialized frame; its answer, if its joint state is there."""
        msg = self._decode(raw_cdr.read_image, data)
        if msg is None:
            return None
        t_ns = msg.t_ns
        if self.params.inputs.sync == 'latest':
            if self._latest_joints is None:  # answered when the first joint state comes
                self._waiting_frame = (t_ns, msg)
                return None
            return self._control(t_ns, msg, self._latest_joints)
        last = self._pairs.last_paired
        if last is not None and t_ns <= last:
            self._reject(f'frame stamp {t_ns} ns is not newer than the last frame ({last} ns): '
                         'clock went backwards or a frame repeated')
            return None
        pair = self._pairs.add_a(t_ns, msg)
        return None if pair is None else self._control(*pair)

    def _decode(self, read: Callable[[bytes], T], data: bytes) -> T | None:
        """``read(data)``, or None after rejecting a message that does not decode."""
        try:
            return read(data)
        except raw_cdr.CdrDecodeError as exc:
            self._reject(str(exc))
            return None

    def _control(self, t_ns: int, msg: raw_cdr.ImageData, angles: Angles) -> Answer | None:
        try:
            out = self.core.on_frame(t_ns, image_array(msg), angles[0], angles[1])
        except ControllerError as exc:
            self._reject(str(exc))
            return None
        c = out.command
        command = self._cmd.pack(t_ns, (c.arm_target, c.steer_target, c.drive, c.front_target))
        log = None if out.log is None else self._log.pack(t_ns, out.log.values())
        state = None if out.state is None else str(getattr(out.state, 'value', out.state))
        return Answer(t_ns, command, log, state)
