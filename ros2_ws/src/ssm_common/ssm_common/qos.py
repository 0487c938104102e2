"""QoS profiles of ssm-sim's topics (documented in the README's topic table)."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# defined with the topic table, which imports no rclpy (the bag readers use it)
from ssm_common.topics import STREAM_DEPTH  # noqa: F401


def stream(depth: int = STREAM_DEPTH) -> QoSProfile:
    """Reliable, transient local, keep-last ``depth``: the 1 kHz streams.

    Transient local makes start-up order-independent: a node that joins after the plant
    published its first states still receives them (lockstep cannot run ahead of the
    slowest node by more than a few steps, far less than ``depth``). Volatile subscribers
    (``ros2 topic echo`` with default QoS) are compatible with these publishers.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def latched() -> QoSProfile:
    """Reliable, transient local, depth 1: camera_info and state topics for late joiners."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
