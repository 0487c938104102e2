"""Node ``view``: the graph's topics, decimated, on a Foxglove WebSocket server (foxglove-sdk).

Open ``ws://HOST:PORT`` in Foxglove ("Open connection", Foxglove WebSocket) to watch a run
while it happens; load ``foxglove/ssm.json`` for the layout. Each topic of its ``topics``
parameter (default: the layout's, ``core.params.LAYOUT_TOPICS``) becomes a channel with its ROS 2 message definition (``ros2msg``,
from the rosbags Jazzy typestore, as in the bags) and the CDR bytes as they came off the
graph (raw subscriptions: no conversion), with log time = the message's stamp (sim time).
Frames are forwarded at ``image_rate``, the fast streams at ``scalar_rate`` (wall clock),
the rest whole (``core.decimate``).

It never slows the graph: it is not a follower (the plant neither waits for it to start nor
for its progress), and its stream subscriptions are best effort and volatile, so a writer
never waits for it (the latched topics are read reliable transient local depth 1, which
cannot hold a writer back either: keep-last 1). It also costs the graph's two cores little:
the decimated streams (every 1 kHz and 240 Hz topic, ~6000 messages per sim second) are
not taken one callback per message, which cost 0.75 CPU s per sim s and halved the lockstep
RTF (``./scripts/bench --only foxglove``, 2026-12-18: ratio 0.45). They are subscribed
keep-last 1 on a second node, ``view_sampler``, that no executor spins, so DDS keeps only
each topic's newest message, and a wall-clock timer at the fastest forwarding rate takes
that newest message of every topic that is due (``Subscription.handle.take_message``, the
call rclpy's own ``wait_for_message`` and executor make). Only the slow topics (the
controller log, latched topics) arrive by callback. The node spins on rclpy's
EventsExecutor: with the SingleThreadedExecutor the view's main thread cost 3.6 CPU s in an
8 s run, with the EventsExecutor 1.6 (``py-spy``: the single-threaded executor rebuilt its
wait set at every timer tick). What remains, per sim second of a lockstep run at RTF 0.8
(thread CPU from /proc, 2026-12-18): 0.10 s DDS receive (31 us per message of the 3240 the
layout's topics bring every sim second), 0.08 s Python, 0.03 s the WebSocket server. The server drops what a slow client cannot
take (foxglove-sdk's per-client backlog). A latched topic's newest message is forwarded again
when a client subscribes to it (within ``RESEND_PERIOD_S``), so a viewer that connects
mid-run still gets camera_info and the controller state.

Hosted beside the recorder (``tap``: ``ssm_bringup.compose --nodes recorder,view``, what
``./scripts/run --foxglove`` starts when it records), the view subscribes to nothing the
recorder records: the recorder hands it every recorded message with its log time
(``RecorderNode.add_tap``), so the graph's writers deliver each message once, not twice,
and the view's share is the decimation test per message and the forwarded few hundred per
second (``./scripts/bench --only foxglove``: docs/BENCHMARK.md). Only the topics the
recorder does not record (the plant's status) are subscribed as above.
"""
from __future__ import annotations

import sys
import threading

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ssm_bag.writer import typestore
from ssm_common import qos, spin
from ssm_common.msg_class import message_class
from ssm_common.ros_params import declare_params
from ssm_common.topics import TOPICS, TopicSpec
from ssm_view.core.decimate import Decimator, header_stamp_ns, interval_for
from ssm_view.core.params import ViewParams
#: depth of the best-effort stream subscriptions (the view wants the newest, not all)
STREAM_VIEW_DEPTH = 10
#: depth of the sampled (decimated) streams: DDS keeps only the newest message
SAMPLED_DEPTH = 1
#: how often newly subscribed latched channels get their newest message again [s]
RESEND_PERIOD_S = 0.1


class _Subscriptions:
    """foxglove-sdk server listener: notes the channels clients subscribe to (called on the
    server's thread; the node's timer does the logging)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.new: set[str] = set()

    def on_subscribe(self, client, channel) -> None:
        with self.lock:
            self.new.add(channel.topic)

    def on_unsubscribe(self, client, channel) -> None:
        """Nothing to do (a latched topic is resent only on a new subscription)."""

    def take(self) -> set[str]:
        with self.lock:
            out, self.new = self.new, set()
        return out


def view_qos(spec: TopicSpec, depth: int = STREAM_VIEW_DEPTH) -> QoSProfile:
    """Best effort volatile keep-last ``depth`` for streams; the latched profile for latched
    topics."""
    if spec.latched:
        return qos.latched()
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


class ViewNode(Node):
    """Subscribes to the ``topics`` parameter's topics and forwards them to the Foxglove server it runs."""

    def __init__(self, context, stop: spin.StopFlag | None = None, tap=None, **kwargs) -> None:
        """``tap``: a node of this process that records topics and hands them on
        (``recorded_topics()``, ``add_tap(topic, fn)``, ``remove_taps()``: the recorder);
        its topics are forwarded from it instead of subscribed."""
        super().__init__('view', context=context, **kwargs)
        import foxglove
        self.params: ViewParams = declare_params(self, ViewParams)
        p = self.params
        ts = typestore()
        self._now_ns = 0  # newest stamp seen: the log time of messages without a stamp
        self.channels = {}
        self.decimators = {}
        self._latched: dict[str, tuple[bytes, int]] = {}  # newest message of each latched topic
        # decimated streams: sampled by a timer from a node no executor spins (module doc);
        # its own name whatever the command line remaps (``__node:=view`` would rename it too),
        # and no parameter services of its own
        self._sampler = Node('view_sampler', context=context, use_global_arguments=False,
                             start_parameter_services=False)
        self._sampled: list[tuple[str, object, bool]] = []  # (topic, subscription, stamped)
        self._tap = tap
        tapped = set(tap.recorded_topics()) if tap is not None else set()
        self.tapped: list[str] = []  # topics forwarded from the tap
        intervals = []
        for name in p.topics:
            spec = TOPICS[name]
            text, _ = ts.generate_msgdef(spec.msgtype, ros_version=2)
            self.channels[name] = foxglove.Channel(
                name, message_encoding='cdr',
                schema=foxglove.Schema(name=spec.msgtype, encoding='ros2msg', data=text.encode()))
            interval = interval_for(spec, p.image_rate, p.scalar_rate)
            self.decimators[name] = Decimator(interval)
            stamped = spec.stamp != 'last_clock'
            if name in tapped:
                self.tapped.append(name)
            elif interval > 0.0:
                sub = self._sampler.create_subscription(
                    message_class(spec.msgtype), name, _never_called,
                    view_qos(spec, SAMPLED_DEPTH), raw=True)
                self._sampled.append((name, sub, stamped))
                intervals.append(interval)
            else:
                self.create_subscription(message_class(spec.msgtype), name,
                                         self._forwarder(name, stamped, spec.latched),
                                         view_qos(spec), raw=True)
        # the server last: a client that connects sees every channel at once (a client that
        # subscribed to a channel advertised while the channels were still being created was
        # refused "unknown channel" under load, and never got its messages)
        try:
            self._listener = _Subscriptions()
            self.server = foxglove.start_server(name='ssm-sim', host=p.host, port=p.port,
                                                server_listener=self._listener)
        except Exception as exc:  # noqa: BLE001 - foxglove raises its own error types
            self._sampler.destroy_node()
            raise spin.NodeFailure(f'cannot serve Foxglove on {p.host}:{p.port}: {exc}; choose '
                                   f'another port (scripts/view --port N, scripts/run --foxglove N)') from exc
        self.port = self.server.port
        for name in self.tapped:  # the channels exist and the server runs: forward
            tap.add_tap(name, self._tapped(name, TOPICS[name].latched))
        self.create_timer(RESEND_PERIOD_S, self._resend_latched)
        if intervals:
            self.create_timer(min(intervals), self._sample,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'Foxglove WebSocket server on ws://{p.host}:{self.port} '
                               f'({len(self.channels)} channels'
                               + (f', {len(self.tapped)} from the recorder' if self.tapped else '')
                               + ')')

    def _resend_latched(self) -> None:
        for topic in self._listener.take():
            if topic in self._latched:
                data, t = self._latched[topic]
                self.channels[topic].log(data, log_time=t)

    def _sample(self) -> None:
        """Forward the newest message of every sampled topic whose decimator is due (a topic
        not yet due is not taken: DDS keeps replacing its newest message)."""
        for name, sub, stamped in self._sampled:
            if not self.decimators[name].due():
                continue
            newest = None
            with sub.handle:
                while True:  # keep-last 1: at most one, but a burst may have refilled it
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                    if taken is None:
                        break
                    newest = taken[0]
            if newest is not None:
                self._forward(name, newest, stamped, False)

    def _forward(self, name: str, data: bytes, stamped: bool, latched: bool) -> None:
        if stamped:
            try:
                t = header_stamp_ns(data)
            except ValueError:
                return
            self._now_ns = max(self._now_ns, t)
        else:
            t = self._now_ns
        self._deliver(name, data, t, latched)

    def _deliver(self, name: str, data: bytes, t: int, latched: bool) -> None:
        """Keep a latched topic's newest message; log the message if its decimator lets it."""
        if latched:
            self._latched[name] = (data, t)
        if self.decimators[name].take():
            self.channels[name].log(data, log_time=t)

    def _tapped(self, name: str, latched: bool):
        """The tap of ``name``: the recorder gives the log time it recorded the message at."""
        def forward(data: bytes, t: int) -> None:
            self._deliver(name, data, t, latched)
        return forward

    def _forwarder(self, name: str, stamped: bool, latched: bool):
        def forward(data: bytes) -> None:
            self._forward(name, data, stamped, latched)
        return forward

    def close(self) -> None:
        """Stop the server (clients see the connection close) and the sampling node."""
        if self._tap is not None:
            self._tap.remove_taps()
        self.server.stop()
        self._sampler.destroy_node()


def _never_called(_data: bytes) -> None:
    """Callback of the sampled subscriptions: no executor spins their node."""
    raise AssertionError('view_sampler is never spun')


def main(args=None) -> None:
    """Console script ``view``."""
    sys.exit(spin.run(ViewNode, name='view', args=args, executor='events'))
