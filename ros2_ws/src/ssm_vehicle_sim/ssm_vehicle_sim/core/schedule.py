"""Controller commands and when they act: the control latency of ARCHITECTURE.md ("Time").

A command answering camera frame ``j`` (stamped ``t_j = j ms``) acts from step ``j + d``,
``d = sim.control_latency_steps >= 1``: integrating step ``k`` uses the newest command with
``j <= k - d``. In lockstep the plant integrates step ``k`` only once command ``k - d`` is
there (or ``k - d < 0``); in realtime it uses what has arrived and the gap is counted.
"""
from __future__ import annotations

import bisect
import math
import numbers
from dataclasses import dataclass

from ssm_vehicle_sim.core.errors import CommandError


@dataclass(frozen=True)
class Command:
    """Targets from the controller.

    Attributes:
        arm_target: camera arm angle target [rad] (CCW positive).
        steer_target: rear steering angle target [rad] (CCW positive).
        drive: drive fraction in [0, 1]; 0 stops the vehicle (motor off, brake on).
        front_target: front steering angle target [rad] (CCW positive); 0, the default, keeps
            the front wheels straight (the paper's car).

    Raises:
        CommandError: a value is not finite or ``drive`` is outside [0, 1].
    """

    arm_target: float
    steer_target: float
    drive: float
    front_target: float = 0.0

    def __post_init__(self) -> None:
        for name in ('arm_target', 'steer_target', 'drive', 'front_target'):
            value = getattr(self, name)
            # a float (every command of the graph) needs only the finiteness test; the ABC
            # check of numbers.Real was a third of the plant's per-step bookkeeping
            if (type(value) is not float and (isinstance(value, bool)
                                              or not isinstance(value, numbers.Real))) \
                    or not math.isfinite(value):
                raise CommandError(f'command {name} = {value!r} is not a finite number')
        if not 0.0 <= self.drive <= 1.0:
            raise CommandError(f'command drive = {self.drive!r} is outside [0, 1] (0 stops, 1 full duty)')


class CommandSchedule:
    """Received commands by frame index, and which one each plant step uses.

    Counters (all ``int``):
        received: commands stored.
        duplicates: a second command for a frame still held (ignored; the first wins).
        out_of_order: accepted commands for a frame older than the newest received.
        late: accepted commands whose step ``j + d`` had already been integrated.
        missing: steps integrated without their own command ``k - d`` (``k - d >= 0``).

    Args:
        latency_steps: ``d`` >= 1.
    """

    def __init__(self, latency_steps: int) -> None:
        if isinstance(latency_steps, bool) or not isinstance(latency_steps, int) or latency_steps < 1:
            raise CommandError(f'latency_steps must be an integer >= 1, got {latency_steps!r}')
        self.latency = latency_steps
        self._frames: list[int] = []          # sorted frame indices still held
        self._commands: dict[int, Command] = {}
        self._newest = -1                     # newest frame index received
        self._last_step = -1                  # newest step k a command was fetched for
        self._in_use = -1                     # frame of the command that step used
        self.received = 0
        self.duplicates = 0
        self.out_of_order = 0
        self.late = 0
        self.missing = 0

    def add(self, j: int, cmd: Command) -> bool:
        """Store the command answering frame ``j``; return whether it was stored.

        Not stored: a duplicate (counted in ``duplicates``), and a command older than the one
        already in use, which can never act (counted in ``late``).

        Raises:
            CommandError: ``j`` is not a non-negative integer or ``cmd`` is not a valid Command.
        """
        if isinstance(j, bool) or not isinstance(j, int) or j < 0:
            raise CommandError(f'command frame index must be an integer >= 0, got {j!r}')
        if not isinstance(cmd, Command):
            raise CommandError(f'expected a Command, got {type(cmd).__name__}')
        if j in self._commands:
            self.duplicates += 1
            return False
        if j < self._newest:
            self.out_of_order += 1
        if j + self.latency <= self._last_step:
            self.late += 1
        self._newest = max(self._newest, j)
        if j < self._in_use:
            return False
        bisect.insort(self._frames, j)
        self._commands[j] = cmd
        self.received += 1
        return True

    def has(self, j: int) -> bool:
        """True when the command answering frame ``j`` is held: received, and not yet dropped
        because a newer command took over (the command in use is always held)."""
        return j in self._commands

    def ready(self, k: int) -> bool:
        """May step ``k`` be integrated in lockstep (command ``k - d`` present, or ``k - d < 0``)?"""
        j = k - self.latency
        return j < 0 or j in self._commands

    def command_for_step(self, k: int) -> Command | None:
        """The newest command with ``j <= k - d`` (None before any); marks step ``k`` as used.

        Steps must be asked for in non-decreasing order; older commands are then dropped.

        Raises:
            CommandError: ``k`` is smaller than a step already asked for.
        """
        if k < self._last_step:
            raise CommandError(f'step {k} asked for after step {self._last_step}; steps only move forward')
        j = k - self.latency
        if j >= 0 and j not in self._commands and k > self._last_step:
            self.missing += 1
        self._last_step = k
        i = bisect.bisect_right(self._frames, j)
        if i == 0:
            return None
        newest = self._frames[i - 1]
        self._in_use = newest
        for old in self._frames[:i - 1]:   # never needed again
            del self._commands[old]
        del self._frames[:i - 1]
        return self._commands[newest]

    @property
    def in_use(self) -> int | None:
        """Frame of the command the last step was integrated with (None before any)."""
        return self._in_use if self._in_use >= 0 else None

    def __len__(self) -> int:
        return len(self._frames)
