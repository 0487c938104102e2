"""The recorder's ROS-free core: log times, counting, gap checks, progress.

The node (``recorder_node``) hands every serialized message it receives to
``RecorderCore.on_message``; the core takes its log time from the message (header stamp,
/clock value, or the newest /clock for unstamped messages), writes it to the bag, feeds the
topic's gap counter and tells the node when to publish lockstep progress. ``close`` writes
the bag's summary, ``recording_report.json`` and returns the one-line-per-topic summary.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable

from ssm_bag.gaps import GapCounter
from ssm_bag.writer import REPORT_NAME, BagWriter, TopicRecord
from ssm_common.raw_cdr import clock_ns
from ssm_common.topics import NS_PER_MS, expected_count
from ssm_recorder.core.params import RecorderParams


class RecorderCore:
    """Writes serialized messages to the bag and keeps the per-topic accounting.

    Args:
        params: recorder parameters.
        wall_clock: monotonic wall clock [s] (injectable for tests).
    """

    #: compress and write closed chunks in the writer's flush thread (ssm_bag.flush_thread);
    #: the native core brings a thread of its own
    FLUSH_IN_THREAD = True

    def __init__(self, params: RecorderParams,
                 wall_clock: Callable[[], float] = time.monotonic) -> None:
        self.params = params
        self.bag_dir = Path(params.output_dir)
        self._wall = wall_clock
        self.writer = BagWriter(self.bag_dir, max_chunk_bytes=params.max_chunk_bytes,
                                max_chunk_age_s=params.max_chunk_age,
                                compression=params.compression,  # type: ignore[arg-type]
                                custom_data=params.custom_dict(), wall_clock=wall_clock,
                                # compression and writes off the receiving thread, which is
                                # the plant's in ./scripts/run (ssm_bag.flush_thread)
                                flush_in_thread=self.FLUSH_IN_THREAD)
        self.specs = {s.name: s for s in params.topic_specs()}
        self._records: dict[str, TopicRecord] = {n: self.writer.add_topic(s)
                                                 for n, s in self.specs.items()}
        self.gaps = {n: GapCounter(s) for n, s in self.specs.items()}
        self.last_clock_ns: int | None = None
        #: log time [ns] of the message ``on_message`` recorded last (what a tap forwards it at)
        self.last_log_ns = 0
        #: newest stamp [ns] of each recorded 1 kHz stream (None until it first appears)
        self._streams: dict[str, int | None] = {
            n: None for n, s in self.specs.items()
            if s.grid == 'period' and s.period_ns == NS_PER_MS and not s.latched}
        #: per topic, what ``on_message`` needs of it in one tuple (one lookup per message):
        #: its record, its gap counter, whether it is logged at the newest /clock, whether
        #: it is /clock, whether it is a 1 kHz stream that lockstep progress waits for
        self._route = {n: (self._records[n], self.gaps[n], s.stamp == 'last_clock',
                           n == '/clock', n in self._streams) for n, s in self.specs.items()}
        self.progress_ns: int | None = None  # newest progress handed out
        self._next_progress_k = 0
        self.errors: dict[str, int] = {}
        self._t_open = wall_clock()
        self.report: dict | None = None
        self.abandoned = False

    def on_message(self, topic: str, data: bytes | memoryview) -> int | None:
        """Record one serialized message of ``topic``.

        Returns:
            the sim time [ns] to publish as progress now, or None.
        """
        rec, gaps, at_last_clock, is_clock, is_stream = self._route[topic]
        if at_last_clock:
            t = self.last_clock_ns or 0
        else:
            try:
                t = clock_ns(data)
                if t < 0:
                    raise ValueError('a negative stamp cannot be an MCAP log time')
            except Exception:  # undecodable stamp: count it, never crash the recording
                self.errors[topic] = self.errors.get(topic, 0) + 1
                t = self.last_clock_ns or 0
        if is_clock and (self.last_clock_ns is None or t > self.last_clock_ns):
            self.last_clock_ns = t
        self.last_log_ns = t
        self.writer.write(rec, t, data)
        gaps.feed(t)
        if not is_stream:
            return None
        progress = None
        streams = self._streams
        newest = streams[topic]
        if newest is None or t > newest:
            streams[topic] = t
            # consumed_ns() <= t: below the next progress step there is nothing to report
            consumed = (self.consumed_ns() if t // NS_PER_MS >= self._next_progress_k
                        else None)
            if consumed is not None and consumed // NS_PER_MS >= self._next_progress_k:
                period = self.params.progress_period_steps
                self._next_progress_k = (consumed // NS_PER_MS // period + 1) * period
                self.progress_ns = progress = consumed
        return progress

    def consumed_ns(self) -> int | None:
        """Sim time [ns] up to which every 1 kHz stream seen so far has been recorded.

        The minimum over the recorded 1 kHz streams (those that have delivered a message;
        /clock must have) of their newest stamp: in lockstep the command of frame k is the
        last of a step to arrive, so progress t means "everything of steps <= t is in the
        bag", and the plant's end-of-run drain leaves exact counts.
        """
        seen = [t for t in self._streams.values() if t is not None]
        if not seen or ('/clock' in self._streams and self._streams['/clock'] is None):
            return None
        return min(seen)

    def flush_progress(self) -> int | None:
        """Progress [ns] to publish now because it advanced since the last one, else None.

        Called on a wall-clock timer, so that the last steps of a run (after the last multiple
        of ``progress_period_steps``) are reported too.
        """
        consumed = self.consumed_ns()
        if consumed is None or (self.progress_ns is not None and consumed <= self.progress_ns):
            return None
        self.progress_ns = consumed
        return consumed

    def tick(self) -> None:
        """Call periodically (wall time): closes an old chunk while no message arrives."""
        if not self.writer.closed and not self.abandoned:
            self.writer.maybe_flush()

    @property
    def good_bytes(self) -> int:
        """End of the last chunk handed to the OS [B]: the file is readable up to here."""
        return self.writer.flushed_bytes

    def abandon(self) -> int:
        """After a write error (disk full): cut the file back to the last complete chunk.

        Frees the space of the partial chunk (so the logs and the repair have room), leaves
        a file that ``scripts/bag repair`` reads up to that chunk, and releases it. Returns
        the readable size [B]. The bag cannot be closed normally afterwards.
        """
        if not self.abandoned:
            self.abandoned = True
            self.writer.stop_flushing()  # the chunk it failed on is cut off below
            try:
                self.writer._stream.close()
            except (OSError, ValueError):
                pass  # the buffered tail cannot be written either; it is cut off below
            try:
                os.truncate(self.writer.mcap_path, self.good_bytes)
            except OSError:
                pass
        return self.good_bytes

    @property
    def counts(self) -> dict[str, int]:
        """Messages recorded per topic."""
        return {n: r.count for n, r in self._records.items()}

    def build_report(self) -> dict:
        """Per-topic counts, stamps, gaps and expected counts (up to the last /clock)."""
        end = self.last_clock_ns
        topics = {}
        for name, counter in self.gaps.items():
            entry = counter.as_dict()
            entry['type'] = self.specs[name].msgtype
            # sim time starts at 0 in every run, so a topic's grid is counted from there (as
            # scripts/bag check does): frames lost before the first one recorded show
            exp = head = None
            if end is not None:
                exp = expected_count(self.specs[name], 0, end)
                if exp is not None:
                    first = counter.first_ns
                    head = exp if first is None else (
                        expected_count(self.specs[name], 0, first) - 1 if first > 0 else 0)
            entry['expected_to_last_clock'] = exp
            entry['missing_at_start'] = head
            entry['stamp_errors'] = self.errors.get(name, 0)
            entry['ok'] = counter.ok and not head and (exp is None or counter.count <= exp)
            topics[name] = entry
        wall = self._wall() - self._t_open
        total = sum(self.counts.values())
        return {'bag': str(self.bag_dir), 'last_clock_ns': end, 'wall_s': round(wall, 3),
                'messages': total, 'chunks': self.writer.chunks_flushed,
                'all_ok': all(e['ok'] for e in topics.values()), 'topics': topics}

    def close(self) -> str:
        """Finish the bag and write recording_report.json; return the summary text."""
        if self.report is None:
            self.writer.close()
            self.report = self.build_report()
            (self.bag_dir / REPORT_NAME).write_text(json.dumps(self.report, indent=1))
        return summary_text(self.report)


def summary_text(report: dict) -> str:
    """One line per topic: count, first/last stamp [s], missing messages and gaps."""
    lines = [f'bag {report["bag"]}: {report["messages"]} messages, last /clock '
             f'{_sec(report["last_clock_ns"])}']
    width = max((len(n) for n in report['topics']), default=10)
    for name, e in report['topics'].items():
        flags = []
        if e.get('missing_at_start'):
            flags.append(f'{e["missing_at_start"]} missing at the start')
        if e['missing']:
            flags.append(f'{e["missing"]} missing in {e["gaps"]} gaps')
        if e['out_of_order']:
            flags.append(f'{e["out_of_order"]} out of order')
        if e['off_grid']:
            flags.append(f'{e["off_grid"]} off grid')
        exp = e['expected_to_last_clock']
        if exp is not None and exp != e['count']:
            flags.append(f'expected {exp}' + (' (more than the grid holds: another graph on '
                                              'this DDS domain?)' if e['count'] > exp else ''))
        lines.append(f'  {name:<{width}} {e["count"]:>8}  {_sec(e["first_ns"])} .. '
                     f'{_sec(e["last_ns"])}  {"; ".join(flags) or "no gaps"}')
    return '\n'.join(lines)


def _sec(t_ns: int | None) -> str:
    return '-' if t_ns is None else f'{t_ns / 1e9:.3f} s'
