"""Stamped records of named scalars carried in ``sensor_msgs/JointState``.

ssm-sim publishes its diagnostic records (tyre state, controller log, command) as
``sensor_msgs/JointState``: a standard type with a header stamp that ``ros2 topic echo``,
rosbags and Foxglove read without a workspace. The convention: ``name[i]`` names channel
``i`` and ``position[i]`` holds its value; ``velocity`` and ``effort`` stay empty unless a
topic documents otherwise. Units are the ones in the README's topic table.
"""
from __future__ import annotations

from typing import Mapping, Sequence

from sensor_msgs.msg import JointState

from ssm_common import stamps


def make(names: Sequence[str], frame_id: str = '') -> JointState:
    """A reusable message with the channel names filled in (values zero)."""
    msg = JointState()
    msg.header.frame_id = frame_id
    msg.name = list(names)
    msg.position = [0.0] * len(names)
    return msg


def fill(msg: JointState, t_ns: int, values: Sequence[float]) -> JointState:
    """Set stamp [ns] and values (in the order of ``msg.name``) of a message from ``make``."""
    stamps.to_msg(t_ns, msg.header.stamp)
    msg.position = [float(v) for v in values]
    return msg


def read(msg: JointState) -> dict[str, float]:
    """Channel name -> value of a named-scalar record."""
    return dict(zip(msg.name, msg.position))


def pick(msg: JointState, names: Sequence[str]) -> list[float] | None:
    """Values of the given channels, or None when one is missing."""
    values: Mapping[str, float] = read(msg)
    try:
        return [values[n] for n in names]
    except KeyError:
        return None
