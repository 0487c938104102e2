"""Which messages of a bag a playback publishes, and in which order (ROS-free).

``plan_topics`` turns ``--topics`` / ``--exclude`` / ``--remap`` / ``--clock`` into the list
of topics to play; ``messages`` merges their recorded messages into one stream in log-time
order (``Bag.read_raw`` per topic, ``heapq.merge``: each topic keeps its recorded order; at
equal times the topic listed first goes first, so a generated clock tick precedes the
messages it stamps); ``clock_ticks`` makes the ``--clock`` stream; ``ReadAhead`` reads the
stream on a thread, at most N messages ahead of the publisher.
"""
from __future__ import annotations

import heapq
import queue
import threading
from dataclasses import dataclass
from typing import Iterable, Iterator

from ssm_bag import Bag
from ssm_common.topics import TOPICS

#: the name a generated /clock is published on (and a recorded one is skipped for)
CLOCK_TOPIC = '/clock'
CLOCK_TYPE = 'rosgraph_msgs/msg/Clock'


class PlaybackError(Exception):
    """Base of every error of ssm_playback (bad options, a bag that cannot be played)."""


class SelectionError(PlaybackError):
    """``--topics`` / ``--exclude`` / ``--remap`` name a topic the bag lacks, or are malformed."""


@dataclass(frozen=True)
class PlayTopic:
    """One topic of a playback.

    Attributes:
        recorded: its name in the bag.  name: the name it is published on (after ``--remap``).
        msgtype: ``pkg/msg/Type``.  latched: published reliable transient local depth 1
            (as in ``ssm_common.topics``), else as a 1 kHz stream.
        generated: the ``--clock`` stream (not read from the bag).
    """

    recorded: str
    name: str
    msgtype: str
    latched: bool
    generated: bool = False


def parse_remaps(texts: Iterable[str]) -> dict[str, str]:
    """``['FROM:=TO', ...]`` -> ``{FROM: TO}``; SelectionError on a malformed one."""
    out: dict[str, str] = {}
    for text in texts:
        src, sep, dst = text.partition(':=')
        if not sep or not src.startswith('/') or not dst.startswith('/'):
            raise SelectionError(f'--remap {text!r}: expected /FROM:=/TO (absolute topic names), '
                                 f'e.g. /ssm/camera/image_raw:=/replay/image_raw')
        out[src] = dst
    return out


def plan_topics(bag_topics: dict[str, str], *, only: Iterable[str] = (),
                exclude: Iterable[str] = (), remap: dict[str, str] | None = None,
                clock: bool = False) -> list[PlayTopic]:
    """The topics to play, ``/clock`` (generated or recorded) first, the rest sorted.

    ``only`` (``--topics``, empty: all) and ``exclude`` must name topics of the bag; with
    ``clock`` the recorded ``/clock`` is left out and a generated one takes its place.

    Raises:
        SelectionError: an unknown topic in ``only`` / ``exclude`` / ``remap``, two topics
            remapped onto one name, or nothing left to play.
    """
    remap = dict(remap or {})
    available = ', '.join(sorted(bag_topics)) or 'none'
    for flag, names in (('--topics', only), ('--exclude', exclude), ('--remap', remap)):
        for name in names:
            if name not in bag_topics and not (flag == '--remap' and clock and name == CLOCK_TOPIC):
                raise SelectionError(f'{flag}: topic {name!r} is not in the bag; available: '
                                     f'{available}')
    chosen = set(only) or set(bag_topics)
    chosen -= set(exclude)
    if clock:
        chosen.discard(CLOCK_TOPIC)
    out = [PlayTopic(CLOCK_TOPIC, remap.get(CLOCK_TOPIC, CLOCK_TOPIC), CLOCK_TYPE, False,
                     generated=True)] if clock else []
    for name in sorted(chosen, key=lambda n: (n != CLOCK_TOPIC, n)):
        spec = TOPICS.get(name)
        latched = spec is not None and spec.msgtype == bag_topics[name] and spec.latched
        out.append(PlayTopic(name, remap.get(name, name), bag_topics[name], latched))
    names = [t.name for t in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SelectionError(f'--remap puts several topics on {", ".join(dup)}; give each its '
                             f'own name')
    if not [t for t in out if not t.generated]:
        raise SelectionError(f'no topic left to play (bag topics: {available})')
    return out


def clock_ticks(first_ns: int, last_ns: int, period_ns: int) -> Iterator[int]:
    """Multiples of ``period_ns`` from ``first_ns`` (rounded up) to ``last_ns`` [ns]."""
    t = -(-first_ns // period_ns) * period_ns
    while t <= last_ns:
        yield t
        t += period_ns


#: one message of the stream: (log time [ns], index into the topic list, CDR bytes or None
#: for a generated clock tick)
Item = tuple[int, int, 'bytes | None']


def messages(bag: Bag, topics: list[PlayTopic], start_ns: int, end_ns: int,
             clock_period_ns: int = 0) -> Iterator[Item]:
    """The recorded messages of ``topics`` from ``start_ns`` on, merged by log time [ns].

    A latched topic's newest message before ``start_ns`` is not skipped but given at
    ``start_ns`` (it still describes the state then: camera_info, the controller's state).
    With ``clock_period_ns`` > 0 the generated topic gets a tick every that many ns of bag
    time, from ``start_ns`` to ``end_ns``.
    """
    def recorded(i: int, topic: PlayTopic) -> Iterator[Item]:
        held: Item | None = None
        for t, data in bag.read_raw(topic.recorded):
            if t < start_ns:
                if topic.latched:
                    held = (start_ns, i, data)
                continue
            if held is not None:
                yield held
                held = None
            yield t, i, data
        if held is not None:
            yield held

    def ticks(i: int) -> Iterator[Item]:
        for t in clock_ticks(start_ns, end_ns, clock_period_ns):
            yield t, i, None

    streams = [ticks(i) if topic.generated else recorded(i, topic)
               for i, topic in enumerate(topics) if not topic.generated or clock_period_ns > 0]
    return heapq.merge(*streams, key=lambda item: (item[0], item[1]))


class ReadAhead:
    """Reads an item stream on a thread, at most about ``depth`` items ahead of the consumer.

    Items cross the thread in batches of up to ``BATCH`` (one queue hand-over per batch, not
    per message). An exception of the reader (a damaged chunk: ``BagCorruptError``) is
    raised by the iteration.
    """

    BATCH = 64
    _END = object()

    def __init__(self, items: Iterator[Item], depth: int) -> None:
        if depth < 1:
            raise PlaybackError(f'--read-ahead {depth}: must be at least 1 message')
        self._batch = min(self.BATCH, depth)
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, depth // self._batch))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(items,), daemon=True,
                                        name='bag-read-ahead')
        self._thread.start()

    def _run(self, items: Iterator[Item]) -> None:
        batch: list[Item] = []
        try:
            for item in items:
                batch.append(item)
                if len(batch) >= self._batch:
                    if not self._put(batch):
                        return
                    batch = []
            end: object = self._END
        except BaseException as exc:  # noqa: BLE001 - handed to the consumer
            end = exc
        if (not batch or self._put(batch)):
            self._put(end)

    def _put(self, obj: object) -> bool:
        while not self._stop.is_set():
            try:
                self._queue.put(obj, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def __iter__(self) -> Iterator[Item]:
        while True:
            obj = self._queue.get()
            if obj is self._END:
                return
            if isinstance(obj, BaseException):
                raise obj
            yield from obj  # type: ignore[misc]

    def close(self) -> None:
        """Stop the reader thread (at most one queue timeout later)."""
        self._stop.set()
        self._thread.join(timeout=1.0)
