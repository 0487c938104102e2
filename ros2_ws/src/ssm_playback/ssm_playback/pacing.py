"""When a playback publishes: bag time to wall time at a rate, pause and resume (ROS-free).

Bag time ``t`` [ns] is due at wall time ``origin + (t - t0) / rate``; pausing freezes the
bag time, so resuming shifts the origin by the paused wall time and playback goes on where
it stopped (what ``ros2 bag play`` does with space).
"""
from __future__ import annotations

import threading
import time
from typing import Callable


class Pacer:
    """Wall-clock schedule of bag time.

    Args:
        rate: bag seconds per wall second (> 0); None: no pacing (lockstep), nothing waits.
        now: the wall clock [s] (monotonic).
    """

    def __init__(self, rate: float | None, now: Callable[[], float] = time.monotonic) -> None:
        if rate is not None and not rate > 0:
            raise ValueError(f'rate {rate} must be > 0')
        self.rate = rate
        self._now = now
        self._t0_ns = 0
        self._origin = now()
        self._paused_at: float | None = None
        self.changed = threading.Event()  # set on pause / resume, so a waiter re-checks

    def anchor(self, t0_ns: int) -> None:
        """Make bag time ``t0_ns`` [ns] due now (start, and each new loop)."""
        self._t0_ns = t0_ns
        self._origin = self._paused_at if self._paused_at is not None else self._now()

    @property
    def paused(self) -> bool:
        """True between ``pause`` and ``resume``."""
        return self._paused_at is not None

    def pause(self) -> None:
        """Freeze bag time."""
        if self._paused_at is None:
            self._paused_at = self._now()
            self.changed.set()

    def resume(self) -> None:
        """Go on from where the bag time was frozen."""
        if self._paused_at is not None:
            self._origin += self._now() - self._paused_at
            self._paused_at = None
            self.changed.set()

    def toggle(self) -> bool:
        """Pause when playing, resume when paused; returns ``paused`` afterwards."""
        if self.paused:
            self.resume()
        else:
            self.pause()
        return self.paused

    def delay(self, t_ns: int) -> float:
        """Wall seconds until bag time ``t_ns`` [ns] is due (<= 0: due); inf while paused."""
        if self._paused_at is not None:
            return float('inf')
        if self.rate is None:
            return 0.0
        return self._origin + (t_ns - self._t0_ns) * 1e-9 / self.rate - self._now()

    def wait_until_due(self, t_ns: int, stop: threading.Event) -> bool:
        """Sleep until ``t_ns`` is due (through pauses); False when ``stop`` was set first."""
        while not stop.is_set():
            d = self.delay(t_ns)
            if d <= 0:
                return True
            self.changed.clear()
            if d == float('inf'):
                self.changed.wait(0.1)
            elif d > 0.002:
                self.changed.wait(min(d - 0.001, 0.1))  # wakes early on a pause
            else:
                time.sleep(d)
        return False
