"""Gap check: does a topic's stamp sequence follow its lockstep grid?

1 kHz streams have a stamp every 1 ms, the controller log every 10 ms, mocap sample ``n`` at
``round(n * 1e9 / 240)`` ns. A complete lockstep recording has no gap. ``GapCounter`` is
fed stamps in arrival order and counts missing messages (holes in the grid), repeated or
backwards stamps, and stamps off the grid. Used live by the recorder, and on stored stamps
by the analysis and by repair; ``check_stamps`` gives the same statistics of a whole stored
sequence with numpy (one pass of array operations instead of one ``feed`` per stamp: 0.25 CPU s
of ``scripts/analyze`` on a 20 s bag before).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ssm_common.topics import MOCAP_RATE_HZ, NS_PER_S, TopicSpec, mocap_index, mocap_stamp


@dataclass
class GapCounter:
    """Running gap statistics of one topic.

    Attributes:
        spec: the topic (its grid decides what counts as a gap).
        count: stamps fed.
        first_ns: first stamp [ns] (None before the first).
        last_ns: newest stamp [ns] (None before the first).
        missing: messages absent from holes in the grid between first and last.
        gaps: number of holes.
        out_of_order: stamps older than the previous one (or equal to it, on a grid).
        off_grid: stamps that are not on the grid.
        holes: the first few holes as ``(after_ns, before_ns)`` [ns].
    """

    spec: TopicSpec
    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    missing: int = 0
    gaps: int = 0
    out_of_order: int = 0
    off_grid: int = 0
    holes: list[tuple[int, int]] = field(default_factory=list)
    max_holes: int = 20
    #: the stamp that continues the grid without a hole: ``last_ns`` + the period, while
    #: ``last_ns`` is on a period grid (``feed``'s fast path), else None
    _next_ns: int | None = field(default=None, init=False, repr=False, compare=False)

    def _follow(self, t_ns: int, on_grid: bool) -> None:
        """``t_ns`` [ns] is the newest stamp now: set the stamp that would follow it."""
        self._next_ns = t_ns + self.spec.period_ns if on_grid and self.spec.grid == 'period' \
            else None

    def _index(self, t_ns: int) -> int | None:
        """Grid index of ``t_ns`` or None when it is off the grid."""
        if self.spec.grid == 'mocap':
            n = mocap_index(t_ns)
            return n if mocap_stamp(n) == t_ns else None
        p = self.spec.period_ns
        return t_ns // p if t_ns % p == 0 else None

    def feed(self, t_ns: int) -> int:
        """Account for one stamp [ns]; return the messages missing just before it."""
        self.count += 1
        if t_ns == self._next_ns:  # the next grid point: the recorder's case, ~1 kHz per topic
            self.last_ns = t_ns
            self._next_ns = t_ns + self.spec.period_ns
            return 0
        prev = self.last_ns
        if prev is None:
            self.first_ns = self.last_ns = t_ns
            on_grid = self.spec.grid == 'none' or self._index(t_ns) is not None
            if not on_grid:
                self.off_grid += 1
            self._follow(t_ns, on_grid)
            return 0
        if t_ns < prev or (t_ns == prev and self.spec.grid != 'none'):
            # a topic without a grid (unstamped, logged at the newest /clock) may repeat a stamp
            self.out_of_order += 1
            return 0
        self.last_ns = t_ns
        if self.spec.grid == 'none':
            return 0
        i, j = self._index(prev), self._index(t_ns)
        self._follow(t_ns, j is not None)
        if j is None:
            self.off_grid += 1
            return 0
        if i is None or j - i <= 1:
            return 0
        lost = j - i - 1
        self.missing += lost
        self.gaps += 1
        if len(self.holes) < self.max_holes:
            self.holes.append((prev, t_ns))
        return lost

    @property
    def ok(self) -> bool:
        """True when the stamps seen so far follow the grid exactly."""
        return self.missing == 0 and self.out_of_order == 0 and self.off_grid == 0

    def as_dict(self) -> dict:
        """JSON-ready summary (stamps in ns)."""
        return {'count': self.count, 'first_ns': self.first_ns, 'last_ns': self.last_ns,
                'missing': self.missing, 'gaps': self.gaps, 'out_of_order': self.out_of_order,
                'off_grid': self.off_grid, 'holes_ns': [list(h) for h in self.holes],
                'grid': self.spec.grid, 'period_ns': self.spec.period_ns
                if self.spec.grid == 'period' else None}


def grid_index(spec: TopicSpec, t_ns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid indices of stamps ``t_ns`` [ns] (int64 array) and whether each is on the grid
    (``GapCounter._index`` of every element; the grid must not be 'none')."""
    if spec.grid == 'mocap':
        n = (t_ns * MOCAP_RATE_HZ + NS_PER_S // 2) // NS_PER_S  # mocap_index
        return n, (n * NS_PER_S + MOCAP_RATE_HZ // 2) // MOCAP_RATE_HZ == t_ns  # mocap_stamp
    return t_ns // spec.period_ns, t_ns % spec.period_ns == 0


def check_stamps(spec: TopicSpec, stamps_ns) -> GapCounter:
    """Gap statistics of a whole stamp sequence [ns] (in recorded order): what feeding every
    stamp to ``GapCounter.feed`` gives, computed on the array at once.

    The newest accepted stamp ``feed`` compares with is the largest stamp so far (a stamp
    behind it is refused and leaves it), so the running maximum gives every comparison.
    """
    t = np.asarray(stamps_ns, dtype=np.int64).ravel()
    counter = GapCounter(spec)
    if t.size == 0:
        return counter
    gridded = spec.grid != 'none'
    counter.count, counter.first_ns, counter.last_ns = int(t.size), int(t[0]), int(t.max())
    if gridded and not grid_index(spec, t[:1])[1][0]:
        counter.off_grid += 1
    prev, cur = np.maximum.accumulate(t)[:-1], t[1:]
    behind = (cur <= prev) if gridded else (cur < prev)
    counter.out_of_order = int(np.count_nonzero(behind))
    if not gridded:
        return counter
    taken = ~behind
    i, i_on = grid_index(spec, prev)
    j, j_on = grid_index(spec, cur)
    counter.off_grid += int(np.count_nonzero(taken & ~j_on))
    hole = taken & j_on & i_on & (j - i > 1)
    counter.missing = int(np.sum(j[hole] - i[hole] - 1))
    counter.gaps = int(np.count_nonzero(hole))
    first = np.flatnonzero(hole)[:counter.max_holes]
    counter.holes = [(int(prev[k]), int(cur[k])) for k in first]
    return counter
