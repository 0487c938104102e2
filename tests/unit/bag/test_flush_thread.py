"""Chunks written by a background thread (``BagWriter(flush_in_thread=True)``, the recorder's
writer; ``ssm_bag.flush_thread``): the file is byte for byte the one the writer makes without
the thread, every closed chunk reaches the file in order, and a write that fails in the
thread surfaces as the same ``OSError`` at the next flush, with nothing written after it."""
from __future__ import annotations

import threading

import pytest
from rclpy.serialization import serialize_message

import ssm_bag as bag
from ssm_bag.flush_thread import FlushThread
from ssm_bag.writer import BagWriter
from ssm_common.topics import TOPICS


def _write(bag_dir, **kw) -> bytes:
    """One bag of /clock and camera frames (two chunk streams), 1000 steps, with the chunk
    closed by size and, every 100 steps, by age; returns the .mcap bytes."""
    from ssm_common.raw_cdr import ClockWriter, ImageWriter  # no CDR padding left unset
    clock_cdr, image_cdr = ClockWriter(), ImageWriter('camera', 8, 128, 'mono8')
    now = [0.0]
    w = BagWriter(bag_dir, max_chunk_bytes=64 * 1024, max_chunk_age_s=0.05, compression='zstd',
                  wall_clock=lambda: now[0], **kw)
    clock, image = w.add_topic(TOPICS['/clock']), w.add_topic(TOPICS['/ssm/camera/image_raw'])
    for k in range(1000):
        w.write(clock, k * 1_000_000, clock_cdr.pack(k * 1_000_000))
        w.write(image, k * 1_000_000, image_cdr.pack(k * 1_000_000, bytes([k % 256]) * 1024))
        if k % 100 == 99:
            now[0] += 0.1
            w.maybe_flush()
    w.close()
    return w.mcap_path.read_bytes()


def test_the_thread_writes_the_same_file_as_the_caller_would(tmp_path):
    # the same bag name (it is in the file's metadata record), in two folders
    plain = _write(tmp_path / 'plain' / 'bag')
    threaded = _write(tmp_path / 'threaded' / 'bag', flush_in_thread=True)
    assert threaded == plain
    b = bag.open_bag(tmp_path / 'threaded' / 'bag')
    assert b.counts() == {'/clock': 1000, '/ssm/camera/image_raw': 1000}
    assert b.verify() == 2000


def test_a_closed_chunk_reaches_the_file_once_the_thread_has_run(tmp_path):
    from rosgraph_msgs.msg import Clock
    w = BagWriter(tmp_path / 'b', max_chunk_bytes=4096, flush_in_thread=True)
    rec = w.add_topic(TOPICS['/clock'])
    before = w.flushed_bytes
    for _ in range(500):
        w.write(rec, 0, serialize_message(Clock()))
    w.wait_flushed()
    assert w.chunks_flushed >= 1
    assert w.flushed_bytes > before and w.mcap_path.stat().st_size == w.flushed_bytes
    w.close()
    assert bag.open_bag(tmp_path / 'b').counts() == {'/clock': 500}


def test_a_failed_write_in_the_thread_is_raised_at_the_next_flush_and_stops_the_writes(tmp_path):
    from rosgraph_msgs.msg import Clock
    w = BagWriter(tmp_path / 'b', max_chunk_bytes=4096, flush_in_thread=True)
    rec = w.add_topic(TOPICS['/clock'])
    data = serialize_message(Clock())
    for _ in range(200):
        w.write(rec, 0, data)
    w.wait_flushed()
    good = w.flushed_bytes
    real_write = w._stream.write

    def full(_data):
        raise OSError(28, 'No space left on device')
    w._stream.write = full
    with pytest.raises(OSError, match='No space left on device'):
        for _ in range(2000):  # a chunk fails in the thread; a later flush raises it
            w.write(rec, 0, data)
            w._flusher.drain()
    w._stream.write = real_write
    with pytest.raises(OSError, match='No space left on device'):
        w.flush()  # it stays raised
    w.stop_flushing()
    assert w.flushed_bytes == good  # the failed chunk never counted as written
    assert w.mcap_path.stat().st_size <= good + 8192  # and nothing after it was written


def test_tasks_run_in_order_and_the_first_error_drops_the_rest():
    ran, t = [], FlushThread('test')
    for i in range(50):
        t.submit(lambda i=i: ran.append((i, threading.current_thread().name)))
    t.drain()
    assert [i for i, _ in ran] == list(range(50)) and {n for _, n in ran} == {'test'}

    def boom():
        raise ValueError('first')
    t.submit(boom)
    t.submit(lambda: ran.append('after'))
    t.drain()
    with pytest.raises(ValueError, match='first'):
        t.raise_error()
    assert 'after' not in ran
    t.stop()
    t.stop()  # idempotent
    with pytest.raises(RuntimeError, match='stopped'):
        t.submit(lambda: None)
