"""A subscriber for the playback benchmark: every topic of a bag, keep-all, raw bytes.

    python -m ssm_bench.sink BAG       # prints {"received": N, "expected": M, "identical": bool}

Ends when it has as many messages as the bag holds, or ``IDLE_S`` after the last one came.
It spins rclpy's ``EventsExecutor`` (``ssm_common.spin.make_executor('events')``, as every
node of the graph): the ``SingleThreadedExecutor`` rebuilds its wait set for each message
and made this sink, not the player, the bottleneck of the playback figure (4.5 CPU s for a
5 s bag played in 4.2 s, 2026-12-18).
"""
from __future__ import annotations

import json
import sys
import time

IDLE_S = 10.0
START_S = 120.0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from ssm_bag import open_bag
    from ssm_common.msg_class import message_class
    from ssm_common.spin import make_executor
    bag = open_bag(argv[0])
    expected = sum(bag.counts().values())
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('bench_sink', context=ctx)
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got: dict[str, list[bytes]] = {}
    for topic, msgtype in bag.topics().items():
        cls = message_class(msgtype)
        got[topic] = []
        node.create_subscription(cls, topic, got[topic].append, qos, raw=True)
    ex = make_executor('events', ctx)
    ex.add_node(node)
    print('ready', flush=True)
    last, n, t0 = time.monotonic(), 0, time.monotonic()
    while n < expected:
        ex.spin_once(timeout_sec=0.05)
        m = sum(map(len, got.values()))
        if m != n:
            n, last = m, time.monotonic()
        if time.monotonic() - last > (IDLE_S if n else START_S):
            break
    identical = all(got[t] == [d for _, d in bag.read_raw(t)] for t in got)
    print(json.dumps({'received': n, 'expected': expected, 'identical': identical,
                      'wall_s': round(time.monotonic() - t0, 3)}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == '__main__':
    sys.exit(main())
