"""One background thread that writes a bag's closed chunks, in the order they were closed.

Why: closing a chunk costs its compression, its CRC and the write (about 1 ms of CPU for the
1 MiB camera chunk that fills every 64 steps at 1 kHz, and 1-4 ms of wall time on a busy
2-core machine). Done in the thread that receives the messages, that time blocks it; with
the recorder in the plant's process (``./scripts/run``'s default), it blocked the plant, and
with it the whole lockstep loop, every 64 steps. zstd, lz4, zlib-ng's CRC-32
(``ssm_bag.chunk_codec``) and the file write release the GIL, so in a thread of their own
they run beside the plant's Python (rosbag2's compressing writer moves compression off the
recording thread too). Hand-written because the standard library's ``concurrent.futures``
would give a result object per chunk that nobody waits on, and the writer needs a
first-error latch and an ordered drain instead.

Semantics:

* ``submit(fn)``: run ``fn()`` in the thread, after everything submitted before it;
* the first exception ``fn`` raises is kept, every later task is dropped (a bag whose write
  failed must not grow past the failure), and ``raise_error`` raises it in the caller's
  thread, where the recorder's write-failure path (``RecorderNode._write_failed``) handles it;
* ``drain`` waits until every submitted task has run; ``stop`` drains and ends the thread.

A killed process loses what the thread had not written yet: chunks closed in the last few
milliseconds, on top of the open chunks (``max_chunk_age``) that it always loses.
"""
from __future__ import annotations

import queue
import threading
from typing import Callable


def _name_os_thread(name: str) -> None:
    """Give the calling thread ``name`` (its first 15 bytes) in the kernel too, so that
    ``top -H``, ``perf`` and ``/proc/PID/task/*/comm`` show it (Python 3.11 names only its
    own ``threading`` object); best effort: where ``prctl`` is missing the name stays."""
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(15, name.encode()[:15], 0, 0, 0)  # PR_SET_NAME
    except (OSError, AttributeError):
        pass


class FlushThread:
    """A daemon thread that runs submitted writes one after another (see the module doc).

    Args:
        name: the thread's name (shown by ``py-spy``, ``/proc/PID/task/*/comm``).
    """

    def __init__(self, name: str = 'bag-flush') -> None:
        self._tasks: queue.Queue[Callable[[], None] | None] = queue.Queue()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        _name_os_thread(self._thread.name)
        while True:
            task = self._tasks.get()
            try:
                if task is None:
                    return
                if self.error is None:
                    task()
            except BaseException as exc:  # noqa: BLE001 - kept, raised in the caller's thread
                self.error = exc
            finally:
                self._tasks.task_done()

    def submit(self, task: Callable[[], None]) -> None:
        """Run ``task()`` in the thread after the tasks submitted before it."""
        if not self._thread.is_alive():
            raise RuntimeError('the flush thread has stopped')
        self._tasks.put(task)

    def raise_error(self) -> None:
        """Raise the first exception a task raised, if any (it stays kept)."""
        if self.error is not None:
            raise self.error

    def drain(self) -> None:
        """Wait until every task submitted so far has run (or been dropped after an error)."""
        if self._thread.is_alive():
            self._tasks.join()

    def stop(self) -> None:
        """Drain, then end the thread. Idempotent."""
        if self._thread.is_alive():
            self._tasks.put(None)
            self._thread.join()
