"""When the plant may start and advance: start-up and follower gates (ROS-free)."""
from __future__ import annotations

from typing import Iterable


class StartGate:
    """Sim time starts only when every named node is present in the graph."""

    def __init__(self, wait_for_nodes: Iterable[str]) -> None:
        self.required = tuple(wait_for_nodes)

    def missing(self, present: Iterable[str]) -> list[str]:
        """Required node names not (yet) in ``present``."""
        seen = set(present)
        return [n for n in self.required if n not in seen]

    def ready(self, present: Iterable[str]) -> bool:
        """True when no required node is missing."""
        return not self.missing(present)


class FollowerGate:
    """Lockstep back-pressure: followers may lag at most ``window_ns`` behind the plant.

    A follower (the recorder, the mocap) publishes the sim time up to which it has
    consumed every message. The plant does not advance from ``t`` while any follower's
    progress is older than ``t - window_ns``; a follower that has reported nothing yet
    counts as being at -1 ns, so the first window of steps never waits.
    """

    def __init__(self, topics: Iterable[str], window_ns: int) -> None:
        if window_ns <= 0:
            raise ValueError('follower window must be positive [ns]')
        self.window_ns = int(window_ns)
        self.progress: dict[str, int] = {t: -1 for t in topics}

    def update(self, topic: str, t_ns: int) -> None:
        """Record that ``topic``'s follower has consumed everything up to ``t_ns`` [ns]."""
        if t_ns > self.progress.get(topic, -1):
            self.progress[topic] = t_ns

    def allows(self, t_ns: int) -> bool:
        """May the plant integrate from ``t_ns`` [ns] on?"""
        floor = t_ns - self.window_ns
        return all(p >= floor for p in self.progress.values())

    def reached(self, t_ns: int) -> bool:
        """Has every follower consumed everything up to ``t_ns`` [ns] (end-of-run drain)?"""
        return all(p >= t_ns for p in self.progress.values())

    def describe_lag(self, t_ns: int, drain: bool = False) -> str:
        """Human-readable account of which followers hold the plant back."""
        floor = t_ns if drain else t_ns - self.window_ns
        late = [f'{topic} at {p / 1e9:.3f} s' for topic, p in self.progress.items() if p < floor]
        if not late:
            return 'no follower is behind'
        return ('follower(s) too far behind: ' + ', '.join(late) +
                f' (window {self.window_ns / 1e9:.3f} s; is the node running?)')
