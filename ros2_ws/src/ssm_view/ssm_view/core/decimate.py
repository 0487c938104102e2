"""Decimation of the forwarded streams, and the stamps of the forwarded messages (ROS-free).

The view forwards a viewer's worth of the graph: camera frames at ``image_rate``, each fast
stream at ``scalar_rate``, by the wall clock (what a person watching can take in, whatever
the real-time factor of a lockstep run); slower topics pass whole. ``header_stamp_ns`` reads
the ``std_msgs/Header`` stamp at the start of a serialized message (hand-written: the two
integers at bytes 4..12, in the byte order the encapsulation header names; no rclpy or
rosbags conversion per message).
"""
from __future__ import annotations

import struct
import time
from typing import Callable

from ssm_common.topics import NS_PER_S, TopicSpec

#: topics at least this fast are decimated to ``scalar_rate`` [Hz]
FAST_TOPIC_HZ = 200.0
IMAGE_TOPIC = '/ssm/camera/image_raw'


class Decimator:
    """Passes a message when at least ``min_interval_s`` wall seconds passed since the last.

    Args:
        min_interval_s: [s]; 0 passes everything.
        now: monotonic wall clock [s].
    """

    def __init__(self, min_interval_s: float, now: Callable[[], float] = time.monotonic) -> None:
        self.min_interval_s = float(min_interval_s)
        self._now = now
        self._last: float | None = None
        self.passed = self.dropped = 0

    def due(self) -> bool:
        """True when a message arriving now would be forwarded (nothing is counted)."""
        return self._last is None or self._now() - self._last >= self.min_interval_s

    def take(self) -> bool:
        """True when the message now arriving is to be forwarded."""
        t = self._now()
        if self._last is not None and t - self._last < self.min_interval_s:
            self.dropped += 1
            return False
        self._last = t
        self.passed += 1
        return True


def interval_for(spec: TopicSpec, image_rate: float, scalar_rate: float) -> float:
    """Smallest wall interval [s] between forwarded messages of ``spec``'s topic."""
    if spec.name == IMAGE_TOPIC:
        return 1.0 / image_rate
    if spec.latched or spec.grid == 'none':
        return 0.0
    hz = 240.0 if spec.grid == 'mocap' else NS_PER_S / spec.period_ns
    return 1.0 / scalar_rate if hz >= FAST_TOPIC_HZ else 0.0


def header_stamp_ns(data: bytes) -> int:
    """The ``header.stamp`` [ns] of a serialized message that begins with a Header (or the
    value of a ``rosgraph_msgs/Clock``: the same layout).

    Raises:
        ValueError: fewer than 12 bytes.
    """
    if len(data) < 12:
        raise ValueError(f'{len(data)} bytes hold no stamp')
    sec, nsec = struct.unpack_from('<iI' if data[1] == 1 else '>iI', data, 4)
    return sec * NS_PER_S + nsec
