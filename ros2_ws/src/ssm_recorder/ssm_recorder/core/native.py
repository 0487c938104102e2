"""The recorder's core with its hot path in C (``ssm_recorder._native``).

``NativeRecorderCore`` is a ``RecorderCore`` whose ``on_message`` is one C call: the log
time, the open chunks with their message indexes, the counts, the gap counters and the
lockstep progress live in ``native/chunk_core.c``, under one lock, so that two threads can
feed it: the plant's (the hand-over, ``sink``) and a C thread that takes the other nodes'
topics from rcl without the GIL (``start_take``, used by ``recorder_node``). What stays in
Python is what happens once per chunk or once per run: a pump thread takes each set of
closed chunks and hands it to ``BagWriter.write_closed`` (zstd, CRC-32, the chunk and index
records, the file write, as for the Python core), and ``close`` writes the summary, the
metadata and the report. The bag is the same, byte for byte, as the Python core's for the
same messages in the same order (``tests/unit/recorder/test_native_core.py``).

Why: docs/BENCHMARK.md, "Session 12" and "Session 13".
"""
from __future__ import annotations

import threading
import time
from typing import Callable

from ssm_bag.chunks import ClosedChunk
from ssm_recorder.core.params import RecorderParams
from ssm_recorder.core.recorder import RecorderCore

try:
    from ssm_recorder._native import NativeCore
except ImportError as exc:  # not built on this machine (no C compiler or no rcl headers)
    NativeCore = None
    NATIVE_MISSING = (f'the native recorder is not built ({exc}); rebuild ros2_ws with a C '
                      'compiler and the rcl headers (scripts/lib/setup_env.sh), or set '
                      'recorder.native:=false')
else:
    NATIVE_MISSING = ''

_STAMP = {'header': 0, 'clock': 1, 'last_clock': 2}
_GRID = {'none': 0, 'period': 1, 'mocap': 2}
PUMP_WAIT_S = 0.2  # the pump thread checks for its end this often when no chunk closes [s]


def native_available() -> bool:
    """Whether ``ssm_recorder._native`` was built (``NATIVE_MISSING`` says why not)."""
    return NativeCore is not None


class NativeRecorderCore(RecorderCore):
    """``RecorderCore`` with the per-message work in C (see the module docstring).

    Args:
        params: recorder parameters.
        wall_clock: monotonic wall clock [s] of the report; the chunks' age is measured in
            C with ``CLOCK_MONOTONIC`` (``time.monotonic``'s clock).

    Raises:
        RuntimeError: the extension is not built (``NATIVE_MISSING``).
    """

    FLUSH_IN_THREAD = False  # the pump thread writes the closed chunks

    def __init__(self, params: RecorderParams,
                 wall_clock: Callable[[], float] = time.monotonic) -> None:
        if NativeCore is None:
            raise RuntimeError(NATIVE_MISSING)
        super().__init__(params, wall_clock)
        streams: dict[str, int] = {}
        topics = []
        self.topic_index: dict[str, int] = {}
        for i, (name, spec) in enumerate(self.specs.items()):
            rec = self._records[name]
            topics.append((rec.channel_id, streams.setdefault(rec.stream, len(streams)),
                           _STAMP[spec.stamp], name == '/clock', name in self._streams,
                           _GRID[spec.grid], spec.period_ns if spec.grid == 'period' else 0))
            self.topic_index[name] = i
        self.native = NativeCore(topics, params.max_chunk_bytes, params.max_chunk_age,
                                 params.progress_period_steps)
        self._write = self.native.write
        self.pump_error: OSError | None = None
        self._pump = threading.Thread(target=self._pump_chunks, daemon=True,
                                      name=f'flush {self.writer.mcap_path.name}')
        self._pump.start()

    # --- the hot path -------------------------------------------------------------------
    def on_message(self, topic: str, data: bytes | memoryview) -> int | None:
        """Record one serialized message of ``topic`` (``RecorderCore.on_message``)."""
        return self._write(self.topic_index[topic], data)

    def sink(self, topic: str) -> Callable[[bytes], None]:
        """A C callable that records each message of ``topic`` and publishes the progress it
        completes itself (``NativeCore.set_publisher``): the plant's hand-over."""
        return self.native.sink(self.topic_index[topic])

    @property
    def last_log_ns(self) -> int:  # type: ignore[override]
        return self.native.last_log()

    @last_log_ns.setter
    def last_log_ns(self, _value: int) -> None:
        pass  # RecorderCore.__init__ sets it; the C core keeps its own

    @property
    def last_clock_ns(self) -> int | None:  # type: ignore[override]
        return self.native.stats()['last_clock_ns']

    @last_clock_ns.setter
    def last_clock_ns(self, _value: int | None) -> None:
        pass

    @property
    def progress_ns(self) -> int | None:  # type: ignore[override]
        return self.native.stats()['progress_ns']

    @progress_ns.setter
    def progress_ns(self, value: int | None) -> None:
        if value is not None:  # RecorderCore.__init__ sets None, before self.native exists
            self.native.set_progress(value)

    def consumed_ns(self) -> int | None:
        return self.native.consumed()

    def flush_progress(self) -> int | None:
        return self.native.flush_progress()

    @property
    def counts(self) -> dict[str, int]:
        stats = self.native.stats()['topics']
        return {n: stats[i]['count'] for n, i in self.topic_index.items()}

    # --- chunks --------------------------------------------------------------------------
    def _pump_chunks(self) -> None:
        """Write each set of closed chunks as it comes; after a failed write, stop the C
        core (it takes no more messages) and drop every later chunk."""
        from ssm_bag.flush_thread import _name_os_thread
        _name_os_thread(self._pump.name)
        native = self.native
        while True:
            sets = native.next_closed(PUMP_WAIT_S)
            if sets is None:
                continue
            if not sets:
                return  # close_queue(), and nothing left
            if self.pump_error is not None:
                continue
            try:
                self.writer.write_closed([ClosedChunk(start, end, size, [data], indexes)
                                          for start, end, size, data, indexes in sets])
            except Exception as exc:  # noqa: BLE001 - raised by tick() in the node's thread
                self.pump_error = exc if isinstance(exc, OSError) else OSError(
                    f'writing a chunk failed: {exc!r}')
                native.stop()  # no more messages; the later chunks are dropped

    def _end_pump(self) -> None:
        self.native.close_queue()
        if self._pump.is_alive():
            self._pump.join()

    def tick(self) -> None:
        """Close an old chunk while no message arrives; raise a failed write (OSError)."""
        if self.pump_error is not None:
            raise self.pump_error
        if not self.writer.closed and not self.abandoned:
            self.native.maybe_flush()

    def abandon(self) -> int:
        if not self.abandoned:
            self.native.stop()
            self.native.stop_take()
            self._end_pump()
        return super().abandon()

    # --- the end -------------------------------------------------------------------------
    def _sync(self) -> None:
        """Copy the C core's counts, stamps and gaps into the Python records."""
        stats = self.native.stats()
        for name, i in self.topic_index.items():
            s = stats['topics'][i]
            rec = self._records[name]
            rec.count, rec.first_ns, rec.last_ns = s['count'], s['first_ns'], s['last_ns']
            g = self.gaps[name]
            g.count, g.first_ns, g.last_ns = s['gap_count'], s['gap_first_ns'], s['gap_last_ns']
            g.missing, g.gaps = s['missing'], s['gaps']
            g.out_of_order, g.off_grid = s['out_of_order'], s['off_grid']
            g.holes = [tuple(h) for h in s['holes']]
            if s['stamp_errors']:
                self.errors[name] = s['stamp_errors']

    def build_report(self) -> dict:
        self._sync()
        return super().build_report()

    def close(self) -> str:
        """Stop taking, write the last chunks, finish the bag (``RecorderCore.close``).

        Raises:
            OSError: a chunk could not be written (the bag is left for ``scripts/bag
                repair``).
        """
        if self.report is None:
            self.native.stop_take()
            self.native.stop()  # a message after this would be lost: refuse it
            self.native.flush()
            self._end_pump()
            if self.pump_error is not None:
                raise self.pump_error
            self._sync()
        return super().close()

