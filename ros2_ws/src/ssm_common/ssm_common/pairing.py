"""Pairing of two message streams by identical stamps (integer ns).

In lockstep every 1 kHz stream carries the same stamp grid, but two topics from one
publisher may arrive in either order. ``StampPairer`` holds the newest items of each
side until the partner with the same stamp arrives, then hands out the pair in stamp
order. Items older than a delivered pair are dropped (and counted), so memory is bounded.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Generic, TypeVar

A = TypeVar('A')
B = TypeVar('B')


class StampPairer(Generic[A, B]):
    """Matches ``a`` and ``b`` items with equal integer-ns stamps."""

    def __init__(self, max_pending: int = 2000) -> None:
        self._a: OrderedDict[int, A] = OrderedDict()
        self._b: OrderedDict[int, B] = OrderedDict()
        self._max = max_pending
        self.last_paired: int | None = None
        self.dropped = 0

    def add_a(self, t_ns: int, item: A) -> tuple[int, A, B] | None:
        """Offer a first-stream item; return ``(t_ns, a, b)`` when its partner is there."""
        return self._offer(t_ns, item, self._a, self._b, first=True)

    def add_b(self, t_ns: int, item: B) -> tuple[int, A, B] | None:
        """Offer a second-stream item; return ``(t_ns, a, b)`` when its partner is there."""
        return self._offer(t_ns, item, self._b, self._a, first=False)

    def _offer(self, t_ns, item, mine, other, first):
        if self.last_paired is not None and t_ns <= self.last_paired:
            self.dropped += 1
            return None
        partner = other.pop(t_ns, None)
        if partner is None:
            mine[t_ns] = item
            if len(mine) > self._max:
                mine.popitem(last=False)
                self.dropped += 1
            return None
        self.last_paired = t_ns
        for queue in (mine, other):
            while queue and next(iter(queue)) < t_ns:
                queue.popitem(last=False)
                self.dropped += 1
        return (t_ns, item, partner) if first else (t_ns, partner, item)
