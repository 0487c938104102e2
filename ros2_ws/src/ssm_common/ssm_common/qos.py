"""QoS profiles of ssm-sim's topics (documented in the README's topic table)."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Keep-last depth of every 1 kHz stream. Lockstep never lets a follower fall more than
#: ``sim.follower_window_steps`` behind, so this depth covers the worst stall with margin.
STREAM_DEPTH = 1000


def stream(depth: int = STREAM_DEPTH) -> QoSProfile:
    """Reliable, volatile, keep-last ``depth``: the 1 kHz state, image and command streams."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def latched() -> QoSProfile:
    """Reliable, transient local, depth 1: camera_info and state topics for late joiners."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
