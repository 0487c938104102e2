"""Exceptions of the plant core. Each message says what was wrong and what to do."""
from __future__ import annotations


class SimError(Exception):
    """Base of every error raised by ``ssm_vehicle_sim.core``."""


class CourseError(SimError):
    """The course description is inconsistent (for example a tape gap outside the lap)."""


class CommandError(SimError):
    """A command is malformed (non-finite target, unknown frame index)."""


class LockstepTimeout(SimError):
    """Lockstep waited longer than its timeout for a command or a follower's progress."""


class SimulationDiverged(SimError):
    """The state became non-finite or left any physically possible range."""
