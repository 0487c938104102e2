"""The controller, open loop, on a bag's recorded frames and joint states (``scripts/replay``).

``ControllerReplay`` is fed the recorded CDR bytes of ``/ssm/camera/image_raw`` and
``/ssm/vehicle/joint_states`` in log-time order and handles them as the controller node's
callbacks do (``ssm_controller.node``): the same readers (``raw_cdr.read_image`` /
``read_joint_state``), the same conversions (``image_array``, ``joint_positions``), the same
stamp pairing (``StampPairer``, exact sync), the same core (``SsmController.on_frame``) and
the same writers for the command and log bytes. So with the recorded parameters the
replayed commands are the recorded ones byte for byte, and with changed ones they show what
the change does to the controller's answers.

The limit, plainly: **open loop**. The frames and joint states are the recorded ones: the
car in the bag did not react to the replayed commands, so after the first command that
differs, the replay says what the new controller would have answered to what the old one
saw, not where the new one would have driven the car (for that: ``scripts/run --param``).
Parameters changed while the run went on (``scripts/param set``) are not in the run folder
and not replayed; the intrinsics come from the recorded camera_info, applied before the
first frame (the node may have used the fallback parameters for its first frames if the
camera_info reached it later; with the shipped defaults the two agree).
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import yaml

from ssm_bag import Bag
from ssm_common import raw_cdr
from ssm_common.pairing import StampPairer
from ssm_common.params import ParameterError, flat_params, from_flat
from ssm_controller.core.errors import ControllerError
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.law import SsmController
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.record import LOG_FIELDS
from ssm_controller.node import COMMAND_JOINTS, image_array, joint_positions
from ssm_playback.stream import PlaybackError

IMAGE, JOINTS, INFO = '/ssm/camera/image_raw', '/ssm/vehicle/joint_states', '/ssm/camera/camera_info'
COMMAND, LOG, STATE = '/ssm/controller/command', '/ssm/controller/log', '/ssm/controller/state'
#: the parameter files a run folder holds, in the order they are applied (later wins)
RUN_PARAM_FILES = ('scenario_params.yaml', 'launch_overrides.yaml')


class ReplayError(PlaybackError):
    """The bag or the parameters cannot be replayed (missing topic, bad --param, latest sync)."""


def _controller_section(path: Path) -> dict[str, Any]:
    try:
        doc = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ReplayError(f'{path}: cannot read the run\'s parameters ({exc})') from exc
    section = doc.get('controller', {}) if isinstance(doc, dict) else {}
    params = section.get('ros__parameters', {}) if isinstance(section, dict) else {}
    if not isinstance(params, dict):
        raise ReplayError(f'{path}: controller.ros__parameters is not a mapping')
    return flat_params(params)


def recorded_params(run_dir: Path) -> tuple[dict[str, Any], list[Path]]:
    """The controller's parameters of the run in ``run_dir`` (flat names) and the files read.

    ``scripts/run`` writes the scenario as the nodes got it (``scenario_params.yaml``) and its
    own overrides (``launch_overrides.yaml``) into the run folder; the bag's metadata
    custom_data holds only the analysis' vehicle geometry (``l_f``, ``l_r``).
    """
    values: dict[str, Any] = {}
    used = []
    for name in RUN_PARAM_FILES:
        path = run_dir / name
        if path.exists():
            values.update(_controller_section(path))
            used.append(path)
    return values, used


def parse_param_overrides(texts: Iterable[str]) -> dict[str, Any]:
    """``['controller.kp=0.8', ...]`` -> ``{'kp': 0.8}`` (values in YAML)."""
    out: dict[str, Any] = {}
    for text in texts:
        lhs, sep, rhs = text.partition('=')
        node, dot, name = lhs.partition('.')
        if not sep or node != 'controller' or not dot or not name:
            raise ReplayError(f'--param {text!r}: expected controller.NAME=VALUE, e.g. '
                              f'controller.kp=0.8 (only the controller is replayed)')
        try:
            out[name] = yaml.safe_load(rhs)
        except yaml.YAMLError as exc:
            raise ReplayError(f'--param {text!r}: the value is not YAML ({exc})') from exc
    return out


def build_params(values: dict[str, Any]) -> ControllerParams:
    """``ControllerParams`` from flat values, validated (ReplayError names the bad one)."""
    try:
        return from_flat(ControllerParams, values)
    except ParameterError as exc:
        raise ReplayError(f'controller parameters: {exc}') from exc


@dataclass
class ReplayOutput:
    """What the replayed controller published, as (stamp [ns], CDR bytes) per topic."""

    commands: list[tuple[int, bytes]] = field(default_factory=list)
    logs: list[tuple[int, bytes]] = field(default_factory=list)
    states: list[tuple[int, str]] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)


class ControllerReplay:
    """The controller node's input handling and core, without rclpy (see the module doc)."""

    def __init__(self, params: ControllerParams) -> None:
        if params.inputs.sync != 'exact':
            raise ReplayError(f'controller.inputs.sync is {params.inputs.sync!r}: a replay pairs '
                              f'frames and joint states by stamp, which only sync "exact" '
                              f'(the simulation\'s) does; "latest" depends on arrival order')
        self.core = SsmController(params)
        self._pairs: StampPairer[raw_cdr.ImageData, tuple[float, float]] = StampPairer()
        self._cmd = raw_cdr.JointStateWriter(COMMAND_JOINTS)
        self._log = raw_cdr.JointStateWriter(LOG_FIELDS)
        self.out = ReplayOutput()

    def on_info(self, k: list[float], width: int, height: int) -> None:
        """The recorded camera_info's intrinsics."""
        try:
            self.core.set_intrinsics(Intrinsics.from_k(list(k), width, height))
        except ControllerError as exc:
            self.out.refused.append(f'camera_info: {exc}')

    def on_joints(self, data: bytes) -> None:
        try:
            msg = raw_cdr.read_joint_state(data)
        except raw_cdr.CdrDecodeError as exc:
            self.out.refused.append(str(exc))
            return
        angles = joint_positions(msg)
        if angles is None:
            self.out.refused.append('joint_states lacks camera_arm or rear_steer')
            return
        pair = self._pairs.add_b(msg.t_ns, angles)
        if pair is not None:
            self._control(*pair)

    def on_image(self, data: bytes) -> None:
        try:
            msg = raw_cdr.read_image(data)
        except raw_cdr.CdrDecodeError as exc:
            self.out.refused.append(str(exc))
            return
        last = self._pairs.last_paired
        if last is not None and msg.t_ns <= last:
            self.out.refused.append(f'frame stamp {msg.t_ns} ns is not newer than {last} ns')
            return
        pair = self._pairs.add_a(msg.t_ns, msg)
        if pair is not None:
            self._control(*pair)

    def _control(self, t_ns: int, msg: raw_cdr.ImageData, angles: tuple[float, float]) -> None:
        try:
            out = self.core.on_frame(t_ns, image_array(msg), angles[0], angles[1])
        except ControllerError as exc:
            self.out.refused.append(str(exc))
            return
        c = out.command
        self.out.commands.append((t_ns, self._cmd.pack(t_ns, (c.arm_target, c.steer_target,
                                                              c.drive, c.front_target))))
        if out.log is not None:
            self.out.logs.append((t_ns, self._log.pack(t_ns, out.log.values())))
        if out.state is not None:
            self.out.states.append((t_ns, str(getattr(out.state, 'value', out.state))))


def replay_bag(bag: Bag, params: ControllerParams) -> ReplayOutput:
    """Run ``ControllerReplay`` over the bag's frames and joint states in log-time order."""
    for topic in (IMAGE, JOINTS):
        if topic not in bag.topics():
            raise ReplayError(f'bag {bag.path} has no {topic}; a replay needs the recorded '
                              f'frames and joint states (topics: {", ".join(sorted(bag.topics()))})')
    rep = ControllerReplay(params)
    if INFO in bag.topics():
        for _, info in bag.read(INFO):
            rep.on_info(list(info.k), int(info.width), int(info.height))
            break
    frames = ((t, 0, d) for t, d in bag.read_raw(IMAGE))
    joints = ((t, 1, d) for t, d in bag.read_raw(JOINTS))
    handlers = (rep.on_image, rep.on_joints)
    for _, which, data in heapq.merge(frames, joints, key=lambda item: (item[0], item[1])):
        handlers[which](data)
    return rep.out
