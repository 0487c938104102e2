"""An rclpy executor that takes raw subscriptions' messages in batches: the recorder's.

Why hand-written: a node that only takes messages (the recorder, ~6300 per sim second from
ten topics) spent most of its CPU in rclpy's executors, not in its own work. rclpy 7.1.6
(Jazzy) has neither a batch take nor a public wait-set API (no ``rclpy.wait_set``), so this
uses the ``_rclpy.WaitSet`` binding the way ``rclpy.executors.Executor._wait_for_ready_callbacks``
does. Measured on the shared 2-core machine (docs/BENCHMARK.md, issue 17), a subscriber
process taking the recorder's six 1 kHz raw streams and doing nothing with them
(``python -m ssm_bench.take``): 44-53 us of CPU per message with ``EventsExecutor`` (a
wake-up of the executor thread per message), 24-27 us with this class, 19-21 us with
nobody taking (Fast DDS receiving them); ``SingleThreadedExecutor`` 83 us (it rebuilds
its wait set from every node's entities for every message). The recorder process in the
five-process lockstep graph: 0.54 CPU s per sim s with ``EventsExecutor``, 0.42 with this
class (``./scripts/bench --only record``, start-up included).

How: every ``spin_once`` is one *pass*: wait (at most ``SERVICE_PERIOD_S``, or the timeout
given) until a raw subscription has data, then take the messages of every raw subscription
(``Subscription.handle.take_message(msg_type, raw=True)``), one of each in turn
(``take_round_robin``), until every queue is empty, and hand each to its subscription's
callback. Passes
start at least ``BATCH_PERIOD_S`` apart, so that the messages of a few steps arrive while
the thread sleeps and one wake-up takes all of them. Everything else (timers,
services such as the parameter services, QoS event handlers, non-raw subscriptions) is
left to the ``SingleThreadedExecutor`` this class extends, which runs every
``SERVICE_PERIOD_S`` (``can_execute`` hides the raw subscriptions from it).

What it costs a lockstep graph: a message waits at most ``BATCH_PERIOD_S`` longer before
it is taken. The recorder reports progress every 10 steps and the plant runs up to
``sim.follower_window_steps`` (25) ahead of it, so at an RTF r the recorder's progress trails
by at most 5 r + 10 steps: it holds the plant back only above RTF 3 (the five-process
graph's messaging floor alone is ~1.5). Not for nodes whose output the next step waits for
(camera, controller).
Per-topic order is the order DDS delivered; between topics a pass hands on one message of
each in turn, in the order the node created its subscriptions (the recorder's ``/clock``
first).
"""
from __future__ import annotations

import time
from typing import Optional

from rclpy.exceptions import InvalidHandle
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

#: shortest interval between two take passes [s]. The recorder's process CPU from its first
#: message to its last, in ``./scripts/run --duration 5`` at load 9-10 (two runs each, read
#: with a temporary timer): 46-49 us per message with 2 ms, 40-44 us with 5 ms
BATCH_PERIOD_S = 0.005
#: how often timers, services and the other entities are served [s]; also the longest wait.
#: Each time costs a full rclpy wait-set build (~0.5 ms): every 20 ms that was ~10 us per
#: recorded message; the recorder's timers are 0.1 s (chunk age, late progress) and 1 s
SERVICE_PERIOD_S = 0.1


def _is_raw_subscription(entity: object) -> bool:
    return isinstance(entity, Subscription) and entity.raw


def _take_one(sub: Subscription) -> bool:
    """Take one message of ``sub`` and hand it to its callback; False when none is waiting."""
    msg = sub.handle.take_message(sub.msg_type, True)
    if msg is None:
        return False
    if sub._callback_type is Subscription.CallbackType.MessageOnly:
        sub.callback(msg[0])
    else:
        sub.callback(*msg)
    return True


def take_round_robin(subs: list[Subscription]) -> int:
    """Take one message of each subscription in turn until every queue is empty; return
    how many were taken.

    In turn rather than one queue after the other: each 1 kHz stream has about the same
    number of messages waiting (those of the last few steps), so the messages are handed on
    step by step, close to the order they arrived in. A bag chunk closed in the middle of a
    pass then ends at the same step on every topic (as with one message per wake-up),
    instead of one topic a whole batch ahead of the others.
    """
    taken = 0
    while subs:
        subs = [sub for sub in subs if _take_one(sub)]
        taken += len(subs)
    return taken


class BatchExecutor(SingleThreadedExecutor):
    """``SingleThreadedExecutor`` whose raw subscriptions are taken in batches (module doc).

    Args:
        context: the rclpy context.
        batch_period_s: shortest interval between take passes [s].
        service_period_s: how often the other entities are served [s].
    """

    def __init__(self, *, context=None, batch_period_s: float = BATCH_PERIOD_S,
                 service_period_s: float = SERVICE_PERIOD_S) -> None:
        super().__init__(context=context)
        self._batch_s = batch_period_s
        self._service_s = service_period_s
        self._last_pass = 0.0
        self._next_service = 0.0
        self._wait_set = None
        self._wait_set_size = -1
        #: messages taken by the passes so far (for tests and figures)
        self.taken = 0

    def can_execute(self, entity) -> bool:
        """The base executor's rule, except that raw subscriptions are this class's."""
        return not _is_raw_subscription(entity) and super().can_execute(entity)

    def spin_once(self, timeout_sec: Optional[float] = None) -> None:
        """One take pass (waiting up to ``timeout_sec``, at most ``SERVICE_PERIOD_S``), and
        the other entities' ready callbacks when their period is due."""
        now = time.monotonic()
        if now >= self._next_service:
            self._next_service = now + self._service_s
            super().spin_once(timeout_sec=0)
            now = time.monotonic()
        wait_s = self._next_service - now
        if timeout_sec is not None and timeout_sec >= 0:
            wait_s = min(wait_s, timeout_sec)
        idle = min(self._last_pass + self._batch_s - now, wait_s)
        if idle > 0:  # let the next millisecond's messages arrive: one wake-up takes them all
            time.sleep(idle)
            wait_s -= idle
        self._last_pass = time.monotonic()
        self.take_pass(max(wait_s, 0.0))

    def take_pass(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` [s] for data, then take every raw subscription's queue
        empty (``take_round_robin``); return the number of messages taken."""
        subs = [s for node in self.get_nodes() for s in node.subscriptions
                if _is_raw_subscription(s)]
        if not subs:
            if timeout_s > 0:
                time.sleep(timeout_s)
            return 0
        entered = []
        taken = 0
        try:
            for sub in subs:  # held while in the wait set (rclpy's rule for every entity)
                try:
                    sub.handle.__enter__()
                except InvalidHandle:  # destroyed meanwhile: skip it
                    continue
                entered.append(sub)
            with self._context.handle:
                wait_set = self._wait_set_for(len(entered))
                wait_set.clear_entities()
                for sub in entered:
                    wait_set.add_subscription(sub.handle)
                wait_set.wait(int(timeout_s * 1e9))
                # every queue, not only those ready when the wait returned: the others may have
                # data by now, and a pass that took one topic but not another would leave the
                # bag's chunks a batch ahead on the first (an empty take costs ~1 us)
                taken = take_round_robin(entered)
        finally:
            for sub in entered:
                sub.handle.__exit__(None, None, None)
        self.taken += taken
        return taken

    def _wait_set_for(self, n_subscriptions: int):
        if self._wait_set is None or self._wait_set_size != n_subscriptions:
            self._wait_set = _rclpy.WaitSet(n_subscriptions, 0, 0, 0, 0, 0, self._context.handle)
            self._wait_set_size = n_subscriptions
        return self._wait_set
