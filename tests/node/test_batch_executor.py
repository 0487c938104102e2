"""ssm_common.batch_executor: raw subscriptions taken in batches, everything else served."""
from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.node


def _until(executor, cond, timeout_s: float = 20.0) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not cond():
        executor.spin_once(timeout_sec=0.05)
    return cond()


def test_takes_every_message_in_order_and_serves_the_rest(ros_context):
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock

    from ssm_common import qos, raw_cdr
    from ssm_common.batch_executor import BatchExecutor

    node = Node('batch_sink', context=ros_context)
    src = Node('batch_source', context=ros_context)
    raw_a: list[int] = []
    raw_b: list[tuple[int, dict]] = []
    objects: list[int] = []
    ticks: list[float] = []
    sub_a = node.create_subscription(Clock, '/a', lambda d: raw_a.append(raw_cdr.clock_ns(d)),
                                     qos.stream(), raw=True)
    node.create_subscription(Clock, '/b', lambda d, info: raw_b.append((raw_cdr.clock_ns(d), info)),
                             qos.stream(), raw=True)
    sub_c = node.create_subscription(Clock, '/c', lambda m: objects.append(m.clock.nanosec),
                                     qos.stream())
    node.create_timer(0.05, lambda: ticks.append(time.monotonic()))
    pubs = {t: src.create_publisher(Clock, t, qos.stream()) for t in ('/a', '/b', '/c')}
    ex = BatchExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(src)
    try:
        # the base executor never sees the raw subscriptions: they are the passes' own
        assert not ex.can_execute(sub_a) and ex.can_execute(sub_c)
        assert _until(ex, lambda: all(p.get_subscription_count() == 1 for p in pubs.values()))
        w = raw_cdr.ClockWriter()
        n = 300
        for k in range(n):
            pubs['/a'].publish(w.pack(k * 1000))
            pubs['/b'].publish(w.pack(k * 1000 + 1))
            if k < 20:
                pubs['/c'].publish(w.pack(k))
        assert _until(ex, lambda: len(raw_a) == n and len(raw_b) == n and len(objects) == 20
                      and len(ticks) >= 3), (len(raw_a), len(raw_b), len(objects), len(ticks))
    finally:
        ex.shutdown()
        node.destroy_node()
        src.destroy_node()
    assert raw_a == [k * 1000 for k in range(n)]
    assert [t for t, _ in raw_b] == [k * 1000 + 1 for k in range(n)]
    assert all('source_timestamp' in info for _, info in raw_b)  # message-and-info callback
    assert objects == list(range(20))  # a non-raw subscription: the base executor's
    assert ex.taken == 2 * n


def test_passes_are_at_least_the_batch_period_apart(ros_context):
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock

    from ssm_common import qos
    from ssm_common.batch_executor import BatchExecutor

    node = Node('batch_idle', context=ros_context)
    node.create_subscription(Clock, '/idle', lambda d: None, qos.stream(), raw=True)
    ex = BatchExecutor(context=ros_context, batch_period_s=0.03)
    ex.add_node(node)
    try:
        ex.spin_once(timeout_sec=0)
        t0 = time.monotonic()
        ex.spin_once(timeout_sec=0.2)  # waits out the rest of the batch period first
        assert time.monotonic() - t0 >= 0.025
    finally:
        ex.shutdown()
        node.destroy_node()


def test_round_robin_hands_on_one_message_of_each_queue_in_turn():
    from rclpy.subscription import Subscription

    from ssm_common.batch_executor import take_round_robin
    order: list[tuple[str, int]] = []

    class FakeSub:  # the attributes take_round_robin uses, on a queue of k = 0, 1, ...
        def __init__(self, name: str, n: int) -> None:
            self.msg_type, self._callback_type = None, Subscription.CallbackType.MessageOnly
            self.handle = self
            self._queue = [(k, {}) for k in range(n)]
            self.callback = lambda k: order.append((name, k))

        def take_message(self, msg_type, raw):
            return self._queue.pop(0) if self._queue else None

    subs = [FakeSub('clock', 3), FakeSub('odom', 2), FakeSub('command', 4)]
    assert take_round_robin(subs) == 9
    assert order == [('clock', 0), ('odom', 0), ('command', 0), ('clock', 1), ('odom', 1),
                     ('command', 1), ('clock', 2), ('command', 2), ('command', 3)]
