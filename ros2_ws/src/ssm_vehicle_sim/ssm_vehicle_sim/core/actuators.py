"""Camera-arm servo with rotary encoder, and the steering RC servos (rear, front) with dead time.

All servos are a first-order lag towards the target, a rate limit and an angle limit,
advanced once per physics substep ``dt`` by the exact exponential step followed by the rate
clamp::

    a_lag  = target + (a - target) exp(-dt / tau)        (tau = 0: a_lag = target)
    a_next = a + clamp(a_lag - a, -rate_max dt, +rate_max dt),  then |a_next| <= max_angle

The plant holds the resulting angle constant over the RK4 step of that substep. A
steering servo (:class:`SteeringServo`: rear ``delta_r``, front ``delta_f``) sees its targets through a dead time (a FIFO of ``(due time [ns], target)``),
the arm angle is measured by an incremental encoder (quantised to ``2 pi / counts``).
"""
from __future__ import annotations

import math
from collections import deque

from ssm_vehicle_sim.core.errors import SimError
from ssm_vehicle_sim.core.actuator_params import (ArmServoParams, FrontSteerServoParams,
                                                   SteerServoParams)


def clamp(value: float, limit: float) -> float:
    """``value`` limited to ``[-limit, limit]``."""
    return limit if value > limit else -limit if value < -limit else value


def lagged_step(angle: float, target: float, decay: float, max_step: float, max_angle: float,
                dt: float) -> tuple[float, float]:
    """One substep of a servo (module docstring): ``(new angle [rad], rate [rad/s])``.

    Plain scalars, so that the compiled plant step (``core.step_kernel``) runs this very
    function; :meth:`LaggedServo.advance` is its interpreted caller."""
    lagged = target + (angle - target) * decay
    step = lagged - angle
    if step > max_step:
        step = max_step
    elif step < -max_step:
        step = -max_step
    new = angle + step
    new = max_angle if new > max_angle else -max_angle if new < -max_angle else new
    return new, (new - angle) / dt


class LaggedServo:
    """Position servo: first-order lag, rate limit, angle limit.

    Args:
        time_constant: lag tau [s] (0: no lag).
        rate_limit: largest |angular speed| [rad/s].
        max_angle: largest |angle| [rad]; targets are clamped to it.
        dt: substep [s].
        angle: initial angle [rad], also the initial target.
    """

    def __init__(self, time_constant: float, rate_limit: float, max_angle: float, dt: float,
                 angle: float = 0.0) -> None:
        if not (time_constant >= 0.0 and rate_limit > 0.0 and max_angle > 0.0 and dt > 0.0):
            raise SimError('servo needs time_constant >= 0 [s], rate_limit > 0 [rad/s], '
                           'max_angle > 0 [rad] and dt > 0 [s]')
        # floats all (an int from a YAML would give the same numbers, but a second
        # specialisation of the compiled plant step, core.step_kernel)
        self.decay = math.exp(-dt / time_constant) if time_constant > 0.0 else 0.0
        self.max_step = float(rate_limit * dt)
        self.max_angle = float(max_angle)
        self.dt = float(dt)
        self.angle = self._clamp(float(angle))
        self.target = self.angle
        self.rate = 0.0

    def _clamp(self, value: float) -> float:
        return clamp(value, self.max_angle)

    def packed(self) -> tuple[float, float, float, float, float, float]:
        """``(angle, target, decay, max step, max angle, dt)``: ``step_kernel.Servo``."""
        return self.angle, self.target, self.decay, self.max_step, self.max_angle, self.dt

    def set_target(self, target: float) -> None:
        """New target angle [rad] (clamped to the angle limit)."""
        self.target = self._clamp(float(target))

    def advance(self) -> float:
        """Move over one substep; return the new angle [rad]."""
        self.angle, self.rate = lagged_step(self.angle, self.target, self.decay, self.max_step,
                                            self.max_angle, self.dt)
        return self.angle


class DeadTimeLine:
    """A value that follows its inputs after a fixed delay of ``delay_ns`` [ns]."""

    def __init__(self, delay_ns: int, initial: float) -> None:
        if delay_ns < 0:
            raise SimError(f'dead time must be >= 0 ns, got {delay_ns}')
        self.delay_ns = int(delay_ns)
        self.value = float(initial)
        self._queue: deque[tuple[int, float]] = deque()

    def push(self, t_ns: int, value: float) -> None:
        """Input ``value`` given at ``t_ns`` [ns]; it comes out at ``t_ns + delay_ns``."""
        due = t_ns + self.delay_ns
        if self._queue and due < self._queue[-1][0]:
            raise SimError(f'dead-time input at {t_ns} ns is older than the previous one')
        self._queue.append((due, float(value)))

    def value_at(self, t_ns: int) -> float:
        """Output at ``t_ns`` [ns] (times must not decrease between calls)."""
        q = self._queue
        while q and q[0][0] <= t_ns:
            self.value = q.popleft()[1]
        return self.value

    def window(self, t_ns: int, end_ns: int, none_due: int) -> tuple[float, int, float] | None:
        """``(value at t_ns, due time [ns] of the next entry before end_ns, its value)``, with
        ``none_due`` and the value when no entry falls due in ``(t_ns, end_ns)``; None when
        more than one does (the caller then asks :meth:`value_at` substep by substep)."""
        value = self.value_at(t_ns)
        q = self._queue
        if not q or q[0][0] >= end_ns:
            return value, none_due, value
        if len(q) > 1 and q[1][0] < end_ns:
            return None
        return value, q[0][0], q[0][1]

    def __len__(self) -> int:
        return len(self._queue)


def quantise(value: float, step: float) -> float:
    """``value`` rounded to the nearest multiple of ``step`` (ties upwards); step 0: unchanged."""
    if step <= 0.0:
        return value
    return math.floor(value / step + 0.5) * step


class CameraArm:
    """Camera arm: position servo through the reduction gear, angle read by an encoder."""

    def __init__(self, params: ArmServoParams, dt: float, angle: float = 0.0) -> None:
        self.servo = LaggedServo(params.time_constant, params.rate_limit, params.max_angle, dt, angle)
        self.resolution = 2.0 * math.pi / params.encoder_counts

    def command(self, target: float) -> None:
        """Arm target [rad], effective from the next substep."""
        self.servo.set_target(target)

    def advance(self) -> None:
        """Move over one substep."""
        self.servo.advance()

    @property
    def angle(self) -> float:
        """True arm angle [rad] (CCW positive, 0 straight ahead)."""
        return self.servo.angle

    @property
    def measured_angle(self) -> float:
        """Encoder reading [rad]."""
        return quantise(self.servo.angle, self.resolution)


class SteeringServo:
    """A steering RC servo (rear: ``steer_servo``, front: ``front_steer_servo``): dead time,
    then lag, rate and angle limits; the measured angle quantised to ``sensor_resolution``."""

    def __init__(self, params: SteerServoParams | FrontSteerServoParams, dt: float,
                 angle: float = 0.0) -> None:
        self.servo = LaggedServo(params.time_constant, params.rate_limit, params.max_angle, dt, angle)
        self.line = DeadTimeLine(int(round(params.dead_time * 1e9)), self.servo.target)
        self.resolution = params.sensor_resolution

    def command(self, t_ns: int, target: float) -> None:
        """Steering target [rad] given at ``t_ns`` [ns]; reaches the servo after the dead time."""
        self.line.push(t_ns, target)

    def advance(self, t_ns: int) -> None:
        """Move over the substep starting at ``t_ns`` [ns]."""
        self.servo.set_target(self.line.value_at(t_ns))
        self.servo.advance()

    @property
    def angle(self) -> float:
        """True steering angle [rad] (CCW positive: wheels pointing left)."""
        return self.servo.angle

    @property
    def measured_angle(self) -> float:
        """Reported steering angle [rad] (the true one unless ``sensor_resolution`` > 0)."""
        return quantise(self.servo.angle, self.resolution)


RearSteering = SteeringServo
"""The rear steering servo (delta_r), the paper's."""
