"""ROS node ``recorder``: records /clock and the /ssm topics into a rosbag2 MCAP bag.

Thin node: declares ``RecorderParams``, subscribes with ``raw=True`` (serialized CDR, no
deserialisation) to each topic, hands the bytes to ``RecorderCore`` and publishes lockstep
progress (rosgraph_msgs/Clock, reliable) on ``progress_topic``: every
``progress_period_steps`` steps, and on a 0.1 s wall timer when it advanced in between. QoS: 1 kHz streams reliable
volatile keep-last ``STREAM_DEPTH``; latched topics reliable transient local depth 1.
Runs under ``ssm_common.spin.run``: SIGINT / SIGTERM stop the spin loop, then ``close()``
writes the MCAP summary, metadata.yaml and recording_report.json. ``add_tap(topic, fn)``
hands each recorded message of a topic, with its log time, to ``fn`` as well (the live view
hosted in this process, ``ssm_bringup.compose --nodes recorder,view``: one DDS reader per
topic instead of two). The process's executor is
``executor`` (default ``batch``: ``ssm_common.batch_executor``, which takes every queue with
data empty in passes at least 5 ms apart, for a fraction of the CPU rclpy's executors spend per
message); the node itself works under any executor (``--compose`` runs it on the graph's).

With ``native`` (the default, where ``ssm_recorder._native`` is built) the core is
``NativeRecorderCore``: the topics nobody in this process hands over are taken by its C
thread from rcl subscriptions made outside every executor (``_rclpy.Subscription``), the
plant's hand-over is a C callable, and the progress completed on either path is published
from C on the same publisher. A topic with a tap is delivered through rclpy as before.

No progress is reported until every recorded stream (a topic with a stamp grid) has a
matched publisher: DDS matches endpoints asynchronously, and under load a subscription
matched after the plant had run on would miss the frames older than the publisher's
transient-local history (a 2 s run lost its first 500-700 frames that way). Held back by
the missing progress, the plant waits at step ``follower_window_steps``, far inside that
history, so the late match loses nothing.
"""
from __future__ import annotations

import sys
import time
from typing import Callable

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from ssm_common import graph_guard, qos, raw_cdr, spin
from ssm_common.msg_class import message_class
from ssm_common.ros_params import declare_params
from ssm_bag.errors import BagError, repair_hint
from ssm_recorder.core import RecorderCore, RecorderParams
from ssm_recorder.core.native import NATIVE_MISSING, NativeRecorderCore, native_available

FLUSH_TIMER_S = 0.1
UNMATCHED_LOG_PERIOD_S = 5.0  # how often a recorder still waiting for publishers says so [s]
DRAIN_IDLE_S = 0.3  # a stop request ends the drain after this long without a message [s]
#: the native take thread's passes are at least this far apart [us]: one wake-up per batch
#: of messages (as ssm_common.batch_executor), well inside the plant's follower window. A
#: pass (rcl_wait on the subscriptions) costs ~14 us: the thread took 0.043 CPU s per sim s
#: with 0.5 ms, 0.023 with 2 ms, 0.016 with 5 ms (12 s high-speed runs, 2026-12-22)
TAKE_PASS_GAP_US = 5000





def _raise_failure(message: str) -> None:
    """The failure path of a node built without a stop flag (in-process tests)."""
    raise spin.NodeFailure(message)

class RecorderNode(Node):
    """The recorder. ``close()`` finishes the bag (also called by ``main`` on shutdown)."""

    def __init__(self, *, context: Context | None = None, stop: spin.StopFlag | None = None,
                 **kwargs) -> None:
        super().__init__('recorder', context=context, **kwargs)
        self._stop = stop
        self.write_error: str | None = None  # set when the bag could not be written (disk full)
        self.params: RecorderParams = declare_params(self, RecorderParams)
        if self.params.native and not native_available():
            self.get_logger().warning(f'{NATIVE_MISSING}; recording with the Python core')
        self.native = self.params.native and native_available()
        self.core = NativeRecorderCore(self.params) if self.native else RecorderCore(self.params)
        self._progress_pub = self.create_publisher(Clock, self.params.progress_topic,
                                                   qos.stream())
        #: native: topic -> its rcl subscription, taken by the C thread
        self._raw: dict[str, object] = {}
        self._sinks: set[str] = set()  # topics handed over to a C sink
        self._taking = False
        self._progress_msg = raw_cdr.ClockWriter()
        self._draining = False
        self._taps: dict[str, list[Callable[[bytes, int], None]]] = {}
        self._unmatched: dict[str, object] = {}  # stream topic -> subscription with no publisher yet
        self._subs: dict[str, object] = {}  # topic -> its DDS subscription (until taken locally)
        self._t_start = time.monotonic()
        self._next_unmatched_log = self._t_start + UNMATCHED_LOG_PERIOD_S
        for spec in self.core.specs.values():
            sub = self._raw_subscription(spec.name) if self.native else \
                self._python_subscription(spec.name)
            if spec.grid != 'none' and self.params.wait_for_publishers:
                self._unmatched[spec.name] = sub
        if self.native:
            self.core.native.set_publisher(self._progress_pub.handle.pointer,
                                           not self._unmatched)
            self._restart_take()
        graph_guard.guard(self, [s.name for s in self.core.specs.values() if s.grid != 'none'],
                          stop.fail if stop else _raise_failure)
        self.create_timer(FLUSH_TIMER_S, self._tick)
        self.get_logger().info(f'recording {len(self.core.specs)} topics into '
                               f'{self.core.bag_dir}')

    def _profile(self, topic: str):
        return qos.latched() if self.core.specs[topic].latched else qos.stream()

    def _python_subscription(self, topic: str):
        sub = self.create_subscription(message_class(self.core.specs[topic].msgtype), topic,
                                       self._callback(topic), self._profile(topic), raw=True)
        self._subs[topic] = sub
        return sub

    def _raw_subscription(self, topic: str):
        """An rcl subscription outside every executor, for the C take thread."""
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from rclpy.type_support import check_for_type_support
        cls = message_class(self.core.specs[topic].msgtype)
        check_for_type_support(cls)  # what create_subscription does first
        with self.handle:
            raw = _rclpy.Subscription(self.handle, cls, topic,
                                      self._profile(topic).get_c_qos_profile())
        self._raw[topic] = raw
        return raw

    def _restart_take(self) -> None:
        """(Re)start the C take thread on the current rcl subscriptions."""
        self._stop_take()
        if self._raw:
            index = self.core.topic_index
            self.core.native.start_take([(index[t], raw.pointer) for t, raw in self._raw.items()],
                                        self.context.handle.pointer, TAKE_PASS_GAP_US)
            self._taking = True

    def _stop_take(self) -> None:
        if self.native:
            status, _taken = self.core.native.stop_take()  # idempotent
            if self._taking and status < 0:
                self.get_logger().error(f'the native take thread stopped with error {status}')
            self._taking = False

    def _drop_raw(self, topic: str) -> None:
        """Take ``topic`` from the C thread: its rcl subscription goes, the thread goes on
        with the others."""
        self._stop_take()
        self._raw.pop(topic).destroy_when_not_in_use()
        self._restart_take()

    def _destroy_raw(self) -> None:
        self._stop_take()
        for raw in self._raw.values():
            raw.destroy_when_not_in_use()
        self._raw.clear()

    def destroy_node(self) -> None:
        if self.native:
            self._destroy_raw()
        super().destroy_node()

    def subscribed_topics(self) -> set[str]:
        """The topics this recorder receives from DDS (through rclpy or its C thread)."""
        return set(self._subs) | set(self._raw)

    def recorded_topics(self) -> tuple[str, ...]:
        """The topics this recorder subscribes to (its ``topics`` parameter)."""
        return tuple(self.core.specs)

    def take_locally(self, topic: str) -> Callable[[bytes], None]:
        """Record ``topic`` from a node of this process instead of a DDS subscription.

        Destroys the recorder's subscription of ``topic`` and returns the function the
        producing node calls with each message's serialized bytes (in publishing order); the
        message is then recorded, counted and tapped exactly as one received from DDS.
        Called once, before the graph starts (``ssm_bringup.compose.record_locally``).

        Raises:
            KeyError: the recorder does not record ``topic`` (see ``recorded_topics``), or it
                is taken locally already.
        """
        sub = self._subs.pop(topic, None)
        raw = self._raw.get(topic)
        if sub is None and raw is None:
            why = 'is handed over already' if topic in self.core.specs else 'is not recorded'
            raise KeyError(f'{topic} {why}; recorded: {", ".join(self.core.specs)}')
        if sub is not None:
            self.destroy_subscription(sub)
        else:
            self._drop_raw(topic)
        self._unmatched.pop(topic, None)  # its publisher is in this process
        if self.native and not self._unmatched and not self._draining:
            self.core.native.enable_progress(True)  # all_matched() has nothing left to check
        if self.native and not self._taps.get(topic):
            self._sinks.add(topic)
            return self.core.sink(topic)  # one C call per message, progress published in C
        return self._callback(topic)

    def add_tap(self, topic: str, fn: Callable[[bytes, int], None]) -> None:
        """Call ``fn(data, log_time_ns)`` with every message of ``topic`` once it is recorded.

        Raises:
            KeyError: the recorder does not record ``topic`` (see ``recorded_topics``).
        """
        if topic not in self.core.specs:
            raise KeyError(f'{topic} is not recorded; recorded: {", ".join(self.core.specs)}')
        if topic in self._sinks:
            raise KeyError(f'{topic} is handed over to the native recorder already; add its '
                           'taps before take_locally')
        if topic in self._raw:  # taps need the messages in Python: an rclpy subscription
            self._drop_raw(topic)
            sub = self._python_subscription(topic)
            if topic in self._unmatched:
                self._unmatched[topic] = sub
        self._taps.setdefault(topic, []).append(fn)

    def remove_taps(self) -> None:
        """Forget every tap (a closing view)."""
        for fns in self._taps.values():
            fns.clear()

    def all_matched(self) -> bool:
        """Whether every recorded stream has a matched publisher (checked until it has)."""
        if self._unmatched:
            for name, sub in list(self._unmatched.items()):
                if sub.get_publisher_count() > 0:
                    del self._unmatched[name]
            if not self._unmatched:
                self.get_logger().info(f'every recorded stream has a publisher after '
                                       f'{time.monotonic() - self._t_start:.2f} s')
                if self.native and not self._draining:
                    self.core.native.enable_progress(True)
            elif time.monotonic() >= self._next_unmatched_log:
                self._next_unmatched_log += UNMATCHED_LOG_PERIOD_S
                self.get_logger().info('waiting for a publisher on ' + ', '.join(self._unmatched)
                                       + ' before reporting progress')
        return not self._unmatched

    def _publish_progress(self, t_ns: int) -> None:
        if self._draining:
            return  # stopping: no more progress, so a lockstep plant stops producing
        if self._unmatched and not self.all_matched():
            return  # the flush timer reports it once every stream is matched
        if self.native:
            self.core.native.publish(t_ns)  # the C paths' publisher, never backwards
        else:
            self._progress_pub.publish(self._progress_msg.pack(t_ns))

    def _stop_progress(self) -> None:
        """No more progress, so a lockstep plant stops producing (stopping, or failed)."""
        self._draining = True
        if self.native:
            self.core.native.enable_progress(False)

    def _tick(self) -> None:
        """Wall-clock timer: flush an old chunk; report progress the step cadence missed."""
        if self.write_error is not None:
            return
        try:
            self.core.tick()
        except OSError as exc:
            self._write_failed(exc)
            return
        status = self.core.native.stats()['take_status'] if self._taking else 0
        if status < 0:
            self._stop_take()  # the thread has ended its loop: join it
            message = (f'the native take thread stopped (error {status}: rcl refused the wait '
                       'set or memory ran out); restart with -p recorder.native:=false')
            if self._stop is None:
                raise spin.NodeFailure(message)
            self._stop.fail(message)
            return
        if self._unmatched:
            if not self.all_matched():
                return
            t = self.core.consumed_ns()  # what was held back: report it now
            if t is not None:
                self.core.progress_ns = t
                self._publish_progress(t)
            return
        t = self.core.flush_progress()
        if t is not None:
            self._publish_progress(t)

    def _callback(self, topic: str):
        core = self.core
        on_message = core.on_message
        taps = self._taps.setdefault(topic, [])  # the same list add_tap appends to

        def cb(data: bytes) -> None:
            if self.write_error is not None:
                return
            try:
                t = on_message(topic, data)
            except OSError as exc:
                self._write_failed(exc)
                return
            for fn in taps:
                fn(data, core.last_log_ns)
            if t is not None:
                self._publish_progress(t)
        return cb

    def _write_failed(self, exc: OSError) -> None:
        """The disk refused a write (full, or gone): stop recording and say so (exit 1)."""
        clock = self.core.last_clock_ns
        self.write_error = (f'cannot write the bag {self.core.bag_dir}: {exc.strerror or exc}; '
                            f'recording stopped at sim time '
                            f'{"-" if clock is None else f"{clock / 1e9:.3f} s"}')
        self._stop_progress()
        kept = self.core.abandon()
        self.write_error += (f'; the file is kept readable up to its last complete chunk '
                             f'({kept} B): {repair_hint(self.core.bag_dir)}')
        if self._stop is None:
            raise spin.NodeFailure(self.write_error) from exc
        self._stop.fail(self.write_error)

    def drain(self) -> int:
        """Take the messages DDS has already delivered (the producers are stopping too).

        Spins a private executor until no message arrived for ``DRAIN_IDLE_S`` or
        ``drain_timeout`` passed; returns the number of messages drained. No progress is
        published any more, so when the recorder alone is stopped a lockstep plant runs on
        for at most its follower window and the drain ends well before ``drain_timeout``.
        """
        if self.params.drain_timeout <= 0 or not self.context.ok() or self.core.report or \
                self.write_error is not None:
            return 0
        self._stop_progress()
        before = total = sum(self.core.counts.values())
        ex = SingleThreadedExecutor(context=self.context)
        ex.add_node(self)
        start = idle = time.monotonic()
        try:
            while time.monotonic() - start < self.params.drain_timeout and \
                    time.monotonic() - idle < DRAIN_IDLE_S:
                ex.spin_once(timeout_sec=0.02)
                now_total = sum(self.core.counts.values())
                if now_total != total:
                    total, idle = now_total, time.monotonic()
        finally:
            ex.remove_node(self)
            ex.shutdown(timeout_sec=1.0)
        return total - before

    def close(self) -> str:
        """Drain, close the bag; return (and print) the per-topic summary."""
        if self.write_error is not None:  # spin.run has printed it as the node's error
            return f'bag {self.core.bag_dir} left unfinished: {self.write_error}'
        drained = self.drain()
        if drained:
            self.get_logger().info(f'drained {drained} messages after the stop request')
        try:
            text = self.core.close()  # native: stops the take thread first
        except OSError as exc:
            text = (f'bag {self.core.bag_dir} left unfinished ({exc.strerror or exc}); free some '
                    f'space, then {repair_hint(self.core.bag_dir)}')
            print(text, file=sys.stderr, flush=True)
            return text
        if self.native:
            self._destroy_raw()
        print(text, flush=True)
        return text


def main(args: list[str] | None = None) -> None:
    """Console script ``recorder``: exit 0 on a signal (bag closed), 1 if the bag cannot be
    created, 2 for bad parameters (``ssm_common.spin`` conventions)."""

    def make(context, stop) -> RecorderNode:
        try:
            return RecorderNode(context=context, stop=stop)
        except BagError as exc:
            raise spin.NodeFailure(f'cannot record: {exc}') from exc

    sys.exit(spin.run(make, name='recorder', args=args,
                      executor=lambda node: node.params.executor))


if __name__ == '__main__':
    main()
