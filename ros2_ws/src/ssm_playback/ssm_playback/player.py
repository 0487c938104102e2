"""The publishing side of ``scripts/bag play``: one rclpy node, one publisher per topic.

Each message goes out as the recorded serialized CDR bytes (``Publisher.publish(bytes)``,
as the graph's own nodes publish theirs, see ``ssm_common.raw_cdr``), so a subscriber
receives exactly the recorded bytes. QoS as recorded by the graph: 1 kHz streams reliable
transient local keep-last ``STREAM_DEPTH``, latched topics reliable transient local depth 1
(``ssm_common.qos``, by the topic table ``ssm_common.topics``). A generated ``--clock`` tick
is a ``rosgraph_msgs/Clock`` of the bag time.

Lockstep (``settle``): ``Publisher.wait_for_all_acked`` blocks until every matched reliable
subscriber has acknowledged everything published so far, so the player never runs more than
one window (``--lockstep-window``, default ``LOCKSTEP_WINDOW_NS`` of bag time) ahead of the
slowest subscriber's queue and never overwrites a message a subscriber has not yet received.
Each settle costs at least one acknowledgement round trip, about 5 ms: Fast DDS readers
answer a heartbeat after their ``heartbeatResponseDelay`` (5 ms by default), a setting of
the subscriber's process that the player cannot change. So a window of W ms plays at most
W / 5 x real time: 10 ms gave 1.33x, 30 ms 3.0x, 100 ms 3.3x for a 5 s bag into one
keep-all subscriber (2026-12-18 00:29 UTC, load 2, ``scripts/bag play BAG --lockstep
--lockstep-window W`` into ``python -m ssm_bench.sink BAG``). A window sends bursts of W
messages per 1 kHz topic, which a subscriber's queue must hold: the graph's nodes (depth
1000) and keep-all subscribers take any window; give ``--lockstep-window 10`` for
subscribers of depth 10 (``ros2 topic echo``'s default). Fast DDS acknowledges on the
writer's heartbeat, every 3 s by default, which would make each window wait that long: the
lockstep player loads ``fastdds_player.xml`` (a 1 ms heartbeat for its own writers, nothing
else changed) through ``FASTRTPS_DEFAULT_PROFILES_FILE`` unless that is already set. A keep-all subscriber (or
one whose callbacks keep up within its queue depth, 1000 for the graph's nodes) receives
every message however slow it is; a best-effort subscriber is not waited for.
"""
from __future__ import annotations

import os
import threading
import time
from pathlib import Path

from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.publisher import Publisher

from ssm_common import qos, raw_cdr
from ssm_common.msg_class import message_class
from ssm_playback.stream import PlayTopic

#: default bag time the lockstep player may run ahead of the acknowledgements [ns]
#: (``--lockstep-window``): 30 ms, a burst of 30 messages per 1 kHz topic (about 190 of an
#: ssm-sim bag), well within the queues of the graph's nodes (depth 1000)
LOCKSTEP_WINDOW_NS = 30_000_000
#: the largest window [ns]: the player's writers keep the last ``qos.STREAM_DEPTH`` (1000)
#: messages, so at 1 kHz a window must stay below 1 s or unacknowledged ones are overwritten
LOCKSTEP_WINDOW_MAX_NS = 900_000_000
#: wall time of one wait for acknowledgements before the stop flag is looked at again [s]
ACK_POLL_S = 0.1


#: the lockstep player's Fast DDS profile (1 ms writer heartbeat)
FASTDDS_PROFILE = Path(__file__).with_name('fastdds_player.xml')


def use_lockstep_profile() -> bool:
    """Point Fast DDS at ``FASTDDS_PROFILE`` (before the first node is made); False when the
    user's own ``FASTRTPS_DEFAULT_PROFILES_FILE`` is kept."""
    if os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE'):
        return False
    os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(FASTDDS_PROFILE)
    return True


class Player:
    """Publishers of a playback.

    Args:
        context: an initialised rclpy Context.
        topics: what to publish (``stream.plan_topics``), indexed as the stream's items are.
        node_name: the player's node name.
    """

    def __init__(self, context: Context, topics: list[PlayTopic],
                 node_name: str = 'ssm_bag_player') -> None:
        self.node = Node(node_name, context=context, start_parameter_services=False)
        self.topics = topics
        self.publishers: list[Publisher] = [
            self.node.create_publisher(message_class(t.msgtype), t.name,
                                       qos.latched() if t.latched else qos.stream())
            for t in topics]
        self._clock = raw_cdr.ClockWriter()
        self._unacked: set[int] = set()
        self.published = [0] * len(topics)

    def publish(self, index: int, t_ns: int, data: bytes | None) -> None:
        """Publish one item of the stream (``data`` None: a clock tick of bag time ``t_ns``)."""
        self.publishers[index].publish(self._clock.pack(t_ns) if data is None else data)
        self.published[index] += 1
        self._unacked.add(index)

    def settle(self, stop: threading.Event) -> bool:
        """Wait until every matched reliable subscriber acknowledged all that was published.

        Returns False if ``stop`` was set while waiting (``wait_for_all_acked`` without a
        timeout).
        """
        return not self.wait_for_all_acked(None, stop) and not stop.is_set()

    def wait_for_all_acked(self, timeout_s: float | None, stop: threading.Event) -> list[str]:
        """After the last message: wait until every matched reliable subscriber acknowledged
        everything (``timeout_s`` None: however long it takes), so that a subscriber still
        receiving when the player would exit gets the tail (a writer that is destroyed
        takes its unacknowledged messages with it). Returns the topics still unacknowledged
        at the timeout or at ``stop`` (empty: all acknowledged). Without the lockstep
        profile the writers' heartbeat, which the acknowledgements answer, comes every 3 s
        (Fast DDS's default), so this may take that long."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        for index in sorted(self._unacked):
            pub = self.publishers[index]
            while not pub.wait_for_all_acked(Duration(seconds=ACK_POLL_S)):
                if stop.is_set() or (deadline is not None and time.monotonic() >= deadline):
                    return [self.topics[i].name for i in sorted(self._unacked)
                            if not self.publishers[i].wait_for_all_acked(Duration(seconds=0))]
        self._unacked.clear()
        return []

    def subscriber_counts(self) -> list[int]:
        """Matched subscriptions per topic."""
        return [p.get_subscription_count() for p in self.publishers]

    def wait_for_subscribers(self, n: int, timeout_s: float, stop: threading.Event) -> list[str]:
        """Wait up to ``timeout_s`` until every topic has ``n`` subscribers; the topics that
        still have fewer (empty: all have them)."""
        deadline = time.monotonic() + timeout_s
        while True:
            short = [t.name for t, c in zip(self.topics, self.subscriber_counts()) if c < n]
            if not short or stop.is_set() or time.monotonic() >= deadline:
                return short
            time.sleep(0.02)

    def close(self) -> None:
        """Destroy the node (and its publishers)."""
        self.node.destroy_node()
