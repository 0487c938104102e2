"""Tape-lost supervisor: decides from frame stamps whether the controller tracks or stops.

States ``tracking`` and ``lost``. While tracking, frames without tape are tolerated until
the time since the last frame with tape exceeds ``lost_timeout`` (strictly longer); then
the state becomes ``lost`` (the controller holds arm and steering and stops the drive).
From ``lost``, ``resume_frames`` consecutive frames with tape return to ``tracking``.
Before the first frame with tape, the first frame's stamp stands in for the last sighting.
Time comes from the stamps only (integer ns).
"""
from __future__ import annotations

from typing import Literal

State = Literal['tracking', 'lost']
TRACKING: State = 'tracking'
LOST: State = 'lost'


class TapeSupervisor:
    """Tracking/lost state machine.

    Args:
        lost_timeout_ns: longest tolerated time without tape [ns].
        resume_frames: consecutive frames with tape needed to leave ``lost``.
    """

    def __init__(self, lost_timeout_ns: int, resume_frames: int) -> None:
        self.lost_timeout_ns = int(lost_timeout_ns)
        self.resume_frames = int(resume_frames)
        self.state: State = TRACKING
        self.last_seen_ns: int | None = None
        self.good_run = 0
        self._started = False

    @property
    def lost(self) -> bool:
        """True in the ``lost`` state."""
        return self.state == LOST

    def update(self, t_ns: int, found: bool) -> State | None:
        """Feed one frame (stamp [ns], tape found); return the new state if it changed.

        The first frame returns ``tracking`` so that the initial state is announced.
        """
        changed: State | None = None
        if not self._started:
            self._started = True
            self.last_seen_ns = t_ns
            changed = TRACKING
        if found:
            self.last_seen_ns = t_ns
            if self.state == LOST:
                self.good_run += 1
                if self.good_run >= self.resume_frames:
                    self.state = TRACKING
                    self.good_run = 0
                    changed = TRACKING
            return changed
        self.good_run = 0
        assert self.last_seen_ns is not None
        if self.state == TRACKING and t_ns - self.last_seen_ns > self.lost_timeout_ns:
            self.state = LOST
            changed = LOST
        return changed
