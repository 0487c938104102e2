"""The SSM control law: from a camera frame and the measured angles to arm, steer and drive.

Per frame j (stamp t_j):

* arm servo loop, while the tape is seen:
  ``arm_target = clamp(arm_measured + kp * b + kd * db/dt + ki * int(b dt), +-arm_limit)``
  with b the floor bearing of the tape point on the reference row (``geometry``), db/dt
  from consecutive stamps through a first-order low-pass (``derivative_tau``); kp = 1 makes
  the target the arm angle that points the camera at the tape;
* steering, the SSM relation (eq. 1, sign from the paper's conclusion, for the rear axle):
  ``steer_target = clamp(rear_ratio * arm_measured, +-steer_limit)``, rear_ratio = -2, and
  ``front_target = clamp(front_ratio * arm_measured, +-front_steer_limit)``, front_ratio = 0
  (the paper's car; the other mechanisms of docs/PHYSICS.md section 12 set the two ratios);
* drive fraction 1 while tracking.

A frame without tape within ``lost_timeout`` of the last sighting keeps the last arm target
(steering still follows the arm). Beyond it (``supervisor``), state ``lost``: arm and
steering targets (both axles) are held at their last values and the drive is 0 (stop) until
``resume_frames`` consecutive frames see the tape again; the bearing rate restarts from 0.

Time comes only from the integer-ns frame stamps; the same frames give the same outputs
bit for bit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ssm_controller.core.detect import Detection, TapeDetector
from ssm_controller.core.errors import MeasurementError, StampError
from ssm_controller.core.geometry import Intrinsics
from ssm_controller.core.params import ControllerParams
from ssm_controller.core.record import LogCadence, LogRecord
from ssm_controller.core.supervisor import State, TapeSupervisor

_NS = 1e-9


@dataclass(frozen=True)
class ControlCommand:
    """Targets answering one frame (``/ssm/controller/command``).

    Attributes:
        arm_target: camera arm angle target [rad], positive to the left (counter-clockwise).
        steer_target: rear steering angle target [rad].
        drive: drive fraction [0..1]; 0 stops the vehicle.
        front_target: front steering angle target [rad] (0 when ``front_ratio`` is 0).
    """

    arm_target: float
    steer_target: float
    drive: float
    front_target: float = 0.0


@dataclass(frozen=True)
class ControlOutput:
    """Everything one frame produces.

    Attributes:
        command: the targets.
        log: a log record when one is due (every ``log_period`` of stamps), else None.
        state: the new supervisor state when it changed (``tracking`` / ``lost``), else None.
        detection: what the detector saw in this frame.
    """

    command: ControlCommand
    log: LogRecord | None
    state: State | None
    detection: Detection


def _clamp(value: float, limit: float) -> float:
    return min(limit, max(-limit, value))


def _check_angles(arm_measured: float, steer_measured: float) -> None:
    """Raise MeasurementError unless both angles are finite real numbers [rad] (not bool)."""
    for name, value in (('arm_measured', arm_measured), ('steer_measured', steer_measured)):
        if (isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer))
                or not math.isfinite(value)):
            raise MeasurementError(f'{name} = {value!r} is not a finite angle [rad]')


class SsmController:
    """Sensor steering mechanism controller for the rear-steering car.

    Args:
        params: gains, limits, lost handling, camera mounting and fallback intrinsics.
        intrinsics: from CameraInfo; the fallback parameters if None.
    """

    def __init__(self, params: ControllerParams, intrinsics: Intrinsics | None = None) -> None:
        self.detector = TapeDetector(params, intrinsics)
        self._params = params
        self.supervisor = TapeSupervisor(round(params.lost_timeout * 1e9), params.resume_frames)
        self.cadence = LogCadence(round(params.log_period * 1e9))
        self._last_t: int | None = None
        self._held_arm = 0.0
        self._last_steer = 0.0
        self._held_steer = 0.0
        self._last_front = 0.0
        self._held_front = 0.0
        self._prev_bearing: float | None = None
        self._prev_found_t = 0
        self._rate = 0.0
        self._integral = 0.0

    @property
    def params(self) -> ControllerParams:
        """Parameters in use."""
        return self._params

    @property
    def state(self) -> State:
        """``tracking`` or ``lost``."""
        return self.supervisor.state

    def set_params(self, params: ControllerParams) -> None:
        """Apply new parameters (gains, ratio, limits) without resetting the loop's state."""
        self._params = params
        self.detector.set_params(params)
        self.supervisor.lost_timeout_ns = round(params.lost_timeout * 1e9)
        self.supervisor.resume_frames = params.resume_frames
        self.cadence.period_ns = max(1, round(params.log_period * 1e9))

    def set_intrinsics(self, intrinsics: Intrinsics) -> None:
        """Use the intrinsics announced by CameraInfo."""
        self.detector.set_intrinsics(intrinsics)

    def on_frame(self, t_ns: int, image: np.ndarray, arm_measured: float,
                 steer_measured: float) -> ControlOutput:
        """Process frame stamped ``t_ns`` [ns] with the measured arm and steering angles [rad].

        Raises:
            StampError: ``t_ns`` is not an integer >= 0 or not after the previous frame's.
            MeasurementError: a measured angle is not finite.
            ImageError: (subclasses) the frame is empty, of the wrong size or not mono8.
        """
        t_ns = self._check_stamp(t_ns)
        if not (type(arm_measured) is float and type(steer_measured) is float  # the usual case
                and math.isfinite(arm_measured) and math.isfinite(steer_measured)):
            _check_angles(arm_measured, steer_measured)
        arm_measured = float(arm_measured)
        steer_measured = float(steer_measured)
        det = self.detector.detect(image)
        p = self._params
        first = self._last_t is None
        if first:
            self._held_arm = _clamp(arm_measured, p.arm_limit)
            self._last_steer = _clamp(p.rear_ratio * arm_measured, p.steer_limit)
            self._last_front = _clamp(p.front_ratio * arm_measured, p.front_steer_limit)
        was_lost = self.supervisor.lost
        change = self.supervisor.update(t_ns, det.found)
        if self.supervisor.lost:
            if not was_lost:
                self._held_steer, self._held_front = self._last_steer, self._last_front
            self._prev_bearing = None
            arm_t, steer_t, front_t, drive = self._held_arm, self._held_steer, self._held_front, 0.0
        else:
            if det.found:
                self._held_arm = self._arm_law(t_ns, det.bearing, arm_measured)
            steer_t = _clamp(p.rear_ratio * arm_measured, p.steer_limit)
            front_t = _clamp(p.front_ratio * arm_measured, p.front_steer_limit)
            arm_t, drive = self._held_arm, 1.0
        self._last_steer, self._last_front = steer_t, front_t
        self._last_t = t_ns
        log = None
        if self.cadence.due(t_ns):
            log = LogRecord(t_ns, steer_t, steer_measured, steer_t - steer_measured, arm_measured, arm_t,
                            det.offset_px, det.bearing, det.quality,
                            1.0 if self.supervisor.lost else 0.0)
        return ControlOutput(ControlCommand(arm_t, steer_t, drive, front_t), log, change, det)

    def _arm_law(self, t_ns: int, bearing: float, arm_measured: float) -> float:
        """Arm target [rad] from the bearing [rad] of the tape seen in frame ``t_ns``."""
        p = self._params
        if self._prev_bearing is None:
            self._rate = 0.0
        else:
            dt = (t_ns - self._prev_found_t) * _NS
            raw = (bearing - self._prev_bearing) / dt
            alpha = dt / (p.derivative_tau + dt)
            self._rate += alpha * (raw - self._rate)
            if p.ki > 0.0:
                bound = p.integral_limit / p.ki
                self._integral = min(bound, max(-bound, self._integral + bearing * dt))
        self._prev_bearing = bearing
        self._prev_found_t = t_ns
        target = arm_measured + p.kp * bearing + p.kd * self._rate + p.ki * self._integral
        return _clamp(target, p.arm_limit)

    def _check_stamp(self, t_ns: int) -> int:
        if isinstance(t_ns, bool) or not isinstance(t_ns, (int, np.integer)):
            raise StampError(f'frame stamp must be an integer number of ns, got {t_ns!r}')
        t = int(t_ns)
        if t < 0:
            raise StampError(f'frame stamp {t} ns is negative')
        if self._last_t is not None and t <= self._last_t:
            raise StampError(f'frame stamp {t} ns is not after the previous frame ({self._last_t} ns); '
                             'frames must arrive in stamp order, each once')
        return t
