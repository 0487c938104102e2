"""The controller, open loop, on a bag's recorded frames and joint states (``scripts/replay``).

``ControllerReplay`` is fed the recorded CDR bytes of ``/ssm/camera/image_raw`` and
``/ssm/vehicle/joint_states`` in log-time order and hands them to the very object the
controller node's callbacks hand them to (``ssm_controller.core.session.ControllerSession``:
the same readers, pairing, core and writers of the command and log bytes). So with the recorded parameters the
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
from ssm_common.params import ParameterError, flat_params, from_flat
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.session import Answer, ControllerSession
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
        self.out = ReplayOutput()
        self.session = ControllerSession(params, self.out.refused.append)

    def on_info(self, k: list[float], width: int, height: int) -> None:
        """The recorded camera_info's intrinsics."""
        self.session.on_info(k, width, height)

    def on_joints(self, data: bytes) -> None:
        self._keep(self.session.on_joints(data))

    def on_image(self, data: bytes) -> None:
        self._keep(self.session.on_image(data))

    def _keep(self, answer: Answer | None) -> None:
        if answer is None:
            return
        self.out.commands.append((answer.t_ns, answer.command))
        if answer.log is not None:
            self.out.logs.append((answer.t_ns, answer.log))
        if answer.state is not None:
            self.out.states.append((answer.t_ns, answer.state))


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
