"""Parameters of the plant's servos: camera arm, rear steering, front steering.

Part of :class:`~ssm_vehicle_sim.core.params.VehicleSimParams` (groups ``arm_servo``,
``steer_servo``, ``front_steer_servo``); kept apart so ``params`` stays one screenful per idea.
The models are in :mod:`ssm_vehicle_sim.core.actuators`.
"""
from __future__ import annotations

from dataclasses import dataclass

from ssm_common.params import param


@dataclass(frozen=True)
class ArmServoParams:
    """Camera arm: position servo behind a reduction gear, angle read by a rotary encoder."""

    time_constant: float = param(0.005, 'first-order lag of the arm angle (0: none)', unit='s',
                                 low=0.0, high=1.0)
    rate_limit: float = param(20.0, 'largest arm angular speed', unit='rad/s', low=1e-3)
    max_angle: float = param(1.2, 'mechanical limit of |arm angle|', unit='rad', low=0.01, high=3.1)
    encoder_counts: int = param(4096, 'rotary encoder counts per arm revolution (measured angle is '
                                'quantised to 2 pi / counts)', low=4, high=1 << 24)


@dataclass(frozen=True)
class SteerServoParams:
    """Rear steering: RC servo with a replaced controller."""

    dead_time: float = param(0.004, 'delay before a steering target reaches the servo (rounded to ns)',
                             unit='s', low=0.0, high=0.5)
    time_constant: float = param(0.02, 'first-order lag of the steering angle (0: none)', unit='s',
                                 low=0.0, high=1.0)
    rate_limit: float = param(10.0, 'largest steering angular speed', unit='rad/s', low=1e-3)
    max_angle: float = param(0.6, 'limit of |rear steering angle|', unit='rad', low=0.01, high=1.5)
    sensor_resolution: float = param(0.0, 'quantisation of the measured steering angle (0: the true '
                                     'angle is reported)', unit='rad', low=0.0, high=0.1)



@dataclass(frozen=True)
class FrontSteerServoParams:
    """Front steering: an RC servo of the same kind as the rear one (the paper's car has none;
    the front-steer and four-wheel-steer mechanisms of issue 15 use it). With every front
    target 0 it never moves: the front wheels stay at exactly 0 (the paper's car)."""

    dead_time: float = param(0.004, 'delay before a front steering target reaches the servo '
                             '(rounded to ns)', unit='s', low=0.0, high=0.5)
    time_constant: float = param(0.02, 'first-order lag of the front steering angle (0: none)',
                                 unit='s', low=0.0, high=1.0)
    rate_limit: float = param(10.0, 'largest front steering angular speed', unit='rad/s', low=1e-3)
    max_angle: float = param(0.6, 'limit of |front steering angle|', unit='rad', low=0.01, high=1.5)
    sensor_resolution: float = param(0.0, 'quantisation of the measured front steering angle (0: '
                                     'the true angle is reported)', unit='rad', low=0.0, high=0.1)
