"""How well the control loop kept up: age of the acting command, control rate, skipped frames.

At every step ``k`` the plant integrates with the newest command it has whose frame ``j``
satisfies ``j <= k - d`` (``core.schedule``). In lockstep that is always frame ``k - d``;
in realtime on a slow machine it is an older one, and some frames are never answered in
time. ``ControlStats`` counts, without storing a record per step:

* the *command age* ``k - j`` [steps = ms] of the command acting at each step (p50, p99, max;
  ``d`` when the loop keeps up);
* the *effective control rate*: distinct commands that acted, per simulated second [Hz]
  (1000 when every frame is answered in time);
* *skipped frames*: frames up to the newest acting one whose command never acted.
"""
from __future__ import annotations

from collections import Counter


class ControlStats:
    """Counts of the command ages seen by the plant (see the module docstring)."""

    def __init__(self) -> None:
        self._ages: Counter[int] = Counter()   # age [steps] -> steps integrated with it
        self._used = 0                         # distinct frames whose command acted
        self._last_used = -1                   # newest frame whose command acted

    def record(self, k: int, j: int | None) -> None:
        """Step ``k`` was integrated with the command answering frame ``j`` (None: none yet)."""
        if j is None or j < 0:
            return
        self._ages[k - j] += 1
        if j > self._last_used:
            self._used += 1
            self._last_used = j

    def percentile(self, q: float) -> int | None:
        """The age [steps] below or at which a share ``q`` (0..1] of the steps lie."""
        total = sum(self._ages.values())
        if not total:
            return None
        need, seen = q * total, 0
        for age in sorted(self._ages):
            seen += self._ages[age]
            if seen >= need:
                return age
        return max(self._ages)

    def summary(self, sim_s: float, step_ms: float = 1.0) -> dict:
        """Figures for run.json: ages [ms], effective control rate [Hz], skipped frames."""
        p50, p99 = self.percentile(0.5), self.percentile(0.99)
        return {
            'command_age_p50_ms': None if p50 is None else p50 * step_ms,
            'command_age_p99_ms': None if p99 is None else p99 * step_ms,
            'command_age_max_ms': max(self._ages) * step_ms if self._ages else None,
            'control_rate_hz': round(self._used / sim_s, 1) if sim_s > 0 else 0.0,
            'frames_skipped': self._last_used + 1 - self._used if self._used else 0,
        }
