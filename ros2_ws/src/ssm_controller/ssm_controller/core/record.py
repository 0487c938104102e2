"""Controller log records (the 100 Hz ``/ssm/controller/log`` channels) and their cadence.

The paper's controller stored the steering angle and control variables every 10 ms; here a
record is due on the first frame and on every frame whose stamp crosses a multiple of the
log period (``floor(t / period)`` grows), counted on frame stamps only.
"""
from __future__ import annotations

from dataclasses import astuple, dataclass

LOG_FIELDS: tuple[str, ...] = ('steer_target', 'steer_measured', 'steer_error', 'arm_angle',
                               'arm_target', 'tape_offset_px', 'tape_bearing', 'detection_quality',
                               'tape_lost')
"""Channel names of a log record, in the order of the topic table."""


@dataclass(frozen=True)
class LogRecord:
    """One log record; ``t_ns`` is the stamp of the frame it belongs to.

    Attributes:
        t_ns: frame stamp [ns].
        steer_target: rear steering target [rad].  steer_measured: measured steering [rad].
        steer_error: steer_target - steer_measured [rad].
        arm_angle: measured arm angle [rad].  arm_target: arm target [rad].
        tape_offset_px: tape centre column minus cx on the reference row [px] (NaN: no tape).
        tape_bearing: floor bearing of the tape point [rad] (NaN: no tape).
        detection_quality: [0..1].  tape_lost: 1.0 in the ``lost`` state, else 0.0.
    """

    t_ns: int
    steer_target: float
    steer_measured: float
    steer_error: float
    arm_angle: float
    arm_target: float
    tape_offset_px: float
    tape_bearing: float
    detection_quality: float
    tape_lost: float

    def values(self) -> tuple[float, ...]:
        """Channel values in the order of ``LOG_FIELDS``."""
        return astuple(self)[1:]

    def as_dict(self) -> dict[str, float]:
        """Channel name -> value (without the stamp)."""
        return dict(zip(LOG_FIELDS, self.values()))


class LogCadence:
    """Says which frames carry a log record.

    Args:
        period_ns: log period [ns] (10 ms), at least 1.
    """

    def __init__(self, period_ns: int) -> None:
        self.period_ns = max(1, int(period_ns))
        self._last_slot: int | None = None

    def due(self, t_ns: int) -> bool:
        """True for the first frame and each frame whose stamp [ns] enters a new period."""
        slot = t_ns // self.period_ns
        if self._last_slot is None or slot > self._last_slot:
            self._last_slot = slot
            return True
        return False
