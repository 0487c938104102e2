"""The static table of ssm-sim's topics as the recorder and the analysis see them.

For each topic: its message type (rosbags / rosbag2 spelling ``pkg/msg/Type``), whether it
is latched (transient local), where its log time comes from, and the stamp grid a complete
lockstep recording has (used by the gap check and by "expected vs received" counts).
Contract: docs/ARCHITECTURE.md, Topics. This module imports no rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

NS_PER_MS = 1_000_000
NS_PER_S = 1_000_000_000
MOCAP_RATE_HZ = 240
#: Keep-last depth of every 1 kHz stream (``ssm_common.qos`` builds the profiles with it).
#: Lockstep never lets a follower fall more than ``sim.follower_window_steps`` behind, so
#: this depth covers the worst stall with margin.
STREAM_DEPTH = 1000


class UnknownTopicTypeError(ValueError):
    """A topic has no entry in the topic table and no message type was given for it."""

#: where a message's log time comes from: its std_msgs/Header stamp, the Clock value, or
#: the newest /clock seen before it (messages without a stamp)
StampSource = Literal['header', 'clock', 'last_clock']
#: which stamps a complete recording has: every period_ns, the mocap n/240 s grid, or none
GridKind = Literal['period', 'mocap', 'none']


@dataclass(frozen=True)
class TopicSpec:
    """What the recorder knows about one topic.

    Attributes:
        name: topic name.
        msgtype: message type, e.g. ``nav_msgs/msg/Odometry``.
        latched: reliable transient-local depth 1 (else reliable volatile keep-last stream).
        stamp: source of the log time (see ``StampSource``).
        grid: stamp grid of a complete recording (see ``GridKind``).
        period_ns: spacing of consecutive stamps for ``grid == 'period'`` [ns].
    """

    name: str
    msgtype: str
    latched: bool = False
    stamp: StampSource = 'header'
    grid: GridKind = 'period'
    period_ns: int = NS_PER_MS

    @property
    def depth(self) -> int:
        """Keep-last depth of the subscription (and of the offered QoS in the bag)."""
        return 1 if self.latched else STREAM_DEPTH


_TABLE = (
    TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', stamp='clock'),
    TopicSpec('/ssm/vehicle/odom', 'nav_msgs/msg/Odometry'),
    TopicSpec('/ssm/vehicle/joint_states', 'sensor_msgs/msg/JointState'),
    TopicSpec('/ssm/vehicle/tyre_state', 'sensor_msgs/msg/JointState'),
    TopicSpec('/ssm/camera/image_raw', 'sensor_msgs/msg/Image'),
    TopicSpec('/ssm/camera/camera_info', 'sensor_msgs/msg/CameraInfo', latched=True, grid='none'),
    TopicSpec('/ssm/controller/command', 'sensor_msgs/msg/JointState'),
    TopicSpec('/ssm/controller/log', 'sensor_msgs/msg/JointState', period_ns=10 * NS_PER_MS),
    TopicSpec('/ssm/controller/state', 'std_msgs/msg/String', latched=True, stamp='last_clock',
              grid='none'),
    TopicSpec('/ssm/mocap/markers', 'geometry_msgs/msg/PoseArray', grid='mocap'),
    TopicSpec('/ssm/vehicle/status', 'sensor_msgs/msg/JointState', latched=True, grid='none'),
    TopicSpec('/ssm/recorder/progress', 'rosgraph_msgs/msg/Clock', stamp='clock', grid='none'),
    TopicSpec('/ssm/mocap/progress', 'rosgraph_msgs/msg/Clock', stamp='clock', grid='none'),
)

#: every topic of the contract, by name
TOPICS: dict[str, TopicSpec] = {t.name: t for t in _TABLE}

#: the recorder's default topic list (issue 4): the plant's, camera's, controller's, mocap's
DEFAULT_TOPICS: tuple[str, ...] = (
    '/clock', '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state',
    '/ssm/camera/image_raw', '/ssm/camera/camera_info', '/ssm/controller/command',
    '/ssm/controller/log', '/ssm/controller/state', '/ssm/mocap/markers',
)

#: ``name[]`` of ``/ssm/vehicle/joint_states`` (measured angles, position [rad] and velocity
#: [rad/s]): the camera arm (encoder), the rear and the front steering (issue 15; the front
#: stays 0 on a car that is not steered at the front)
JOINT_STATE_NAMES: tuple[str, ...] = ('camera_arm', 'rear_steer', 'front_steer')
#: ``name[]`` of ``/ssm/controller/command``: arm and steering targets [rad], drive fraction
#: [0..1] in ``position[]``; ``front_steer`` last, so readers by index of the first three keep
#: working, and a command without it (recorded before issue 15) means a front target of 0
COMMAND_NAMES: tuple[str, ...] = ('camera_arm', 'rear_steer', 'rear_drive', 'front_steer')


def spec_for(name: str, msgtype: str | None = None) -> TopicSpec:
    """The spec of topic ``name``; an unknown topic needs ``msgtype`` (no grid check then)."""
    if name in TOPICS and msgtype in (None, TOPICS[name].msgtype):
        return TOPICS[name]
    if msgtype is None:
        raise UnknownTopicTypeError(
            f'topic {name!r} is not in the topic table ({", ".join(TOPICS)}); give its type as '
            f'"{name}:pkg/msg/Type"')
    return TopicSpec(name, msgtype, grid='none', stamp='last_clock')


def mocap_stamp(n: int) -> int:
    """Stamp [ns] of mocap sample ``n``: n/240 s rounded to the nearest ns (never a tie)."""
    return (n * NS_PER_S + MOCAP_RATE_HZ // 2) // MOCAP_RATE_HZ


def mocap_index(t_ns: int) -> int:
    """Nearest mocap sample index of stamp ``t_ns`` [ns]."""
    return (t_ns * MOCAP_RATE_HZ + NS_PER_S // 2) // NS_PER_S


def expected_count(spec: TopicSpec, first_ns: int, end_ns: int) -> int | None:
    """Messages a complete recording of ``spec`` has from stamp ``first_ns`` to ``end_ns`` [ns].

    None for topics without a grid. ``end_ns`` is the sim end (the last /clock stamp).
    """
    if spec.grid == 'none' or end_ns < first_ns:
        return None if spec.grid == 'none' else 0
    if spec.grid == 'mocap':
        return end_ns * MOCAP_RATE_HZ // NS_PER_S - mocap_index(first_ns) + 1
    return (end_ns - first_ns) // spec.period_ns + 1
