"""Parameters of the controller node (``controller: ros__parameters:``).

The SSM law (docs/CAMERA_AND_CONTROL.md): the arm servo loop points the camera at the tape,
``arm_target = arm_measured + kp * bearing + kd * d(bearing)/dt + ki * integral(bearing)``,
and each steered axle follows the measured arm: ``rear target = rear_ratio * arm_measured``
(eq. 1 with the sign of the paper's conclusion, -2), ``front target = front_ratio *
arm_measured`` (0: the paper's car, front not steered; the front-steer and reverse-phase
four-wheel-steer mechanisms of docs/PHYSICS.md section 12 set it). The camera mounting and the fallback
intrinsics describe the camera on the robot; they equal the ssm_camera defaults.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import ssm_common.facts as facts
from ssm_common.params import ParameterError, param


@dataclass(frozen=True)
class DetectParams:
    """Tape detection in the band of rows around the reference (centre) row."""

    threshold_mode: str = param('otsu', 'how the tape/floor threshold is chosen per frame',
                                choices=('otsu', 'fixed'))
    fixed_threshold: int = param(125, 'grey level separating tape from floor in fixed mode',
                                 unit='DN', low=1, high=254)
    min_contrast: float = param(40.0, 'smallest difference of the mean tape and mean floor levels '
                                'that counts as tape', unit='DN', low=1.0, high=255.0)
    noise_margin: float = param(3.0, 'floor standard deviations added to the floor mean before '
                                'weighting pixels for the centroid', unit='-', low=0.0, high=10.0)
    band_half_rows: int = param(16, 'rows above and below the reference row used for the fit',
                                unit='px', low=1, high=63)
    fit_order: int = param(2, 'order of the polynomial column(row) fitted through the row centroids '
                           '(1 line, 2 parabola for curved tape)', unit='-', low=1, high=2)
    min_stripe_px: int = param(2, 'fewest bright pixels in a row that count as a stripe', unit='px',
                               low=1, high=128)
    max_stripe_px: int = param(48, 'most bright pixels in a row that count as a stripe (more is not '
                               'the tape)', unit='px', low=1, high=128)
    min_quality: float = param(0.3, 'smallest fraction of band rows with a stripe for a detection',
                               unit='-', low=0.0, high=1.0)


@dataclass(frozen=True)
class InputParams:
    """How the node subscribes to its inputs (match them to the camera driver on a robot)."""

    reliability: str = param('reliable', 'QoS reliability of the image, joint_states and camera_info '
                             'subscriptions (best_effort for most real camera drivers)',
                             choices=('reliable', 'best_effort'))
    durability: str = param('transient_local', 'QoS durability of the input subscriptions '
                            '(transient_local lets the node join after the camera started; use '
                            'volatile for drivers that publish volatile)',
                            choices=('transient_local', 'volatile'))
    sync: str = param('exact', 'exact: pair each frame with the joint state of the same stamp '
                      '(lockstep simulation); latest: use the newest joint state (real robot)',
                      choices=('exact', 'latest'))
    depth: int = param(1000, 'history depth of the image and joint_states subscriptions: 1000 '
                       'keeps every message (lockstep), 1 only the newest, so a controller that '
                       'falls behind answers the latest frame instead of a queue of stale ones '
                       '(realtime, and a camera pipeline on a robot)', low=1, high=1000)
    executor: str = param('events', 'rclpy executor of the node', choices=('events', 'single_threaded'))


@dataclass(frozen=True)
class ControllerParams:
    """Gains, limits, tape-lost handling, camera mounting and fallback intrinsics."""

    kp: float = param(1.0, 'arm gain on the tape bearing (1 points the arm at the tape)', unit='-',
                      low=0.0, high=5.0, dynamic=True)
    kd: float = param(0.0, 'arm gain on the rate of the tape bearing', unit='s', low=0.0, high=0.1,
                      dynamic=True)
    ki: float = param(0.0, 'arm gain on the integral of the tape bearing', unit='1/s', low=0.0,
                      high=100.0, dynamic=True)
    derivative_tau: float = param(0.003, 'time constant of the low-pass filter on the bearing rate',
                                  unit='s', low=0.0, high=0.1, dynamic=True)
    integral_limit: float = param(0.1, 'largest magnitude of the integral term', unit='rad',
                                  low=0.0, high=1.0, dynamic=True)
    arm_limit: float = param(0.8, 'largest magnitude of the arm target', unit='rad', low=0.0,
                             high=1.6)
    rear_ratio: float = param(-2.0, 'rear steering angle per measured arm angle (eq. 1: -2; 0: rear '
                              'not steered)', unit='-', low=-4.0, high=0.0, dynamic=True)
    front_ratio: float = param(0.0, 'front steering angle per measured arm angle (0: front not '
                               'steered, the paper\'s car; docs/PHYSICS.md section 12)', unit='-',
                               low=0.0, high=4.0, dynamic=True)
    steer_limit: float = param(0.6, 'largest magnitude of the rear steering target', unit='rad',
                               low=0.0, high=1.2)
    front_steer_limit: float = param(0.6, 'largest magnitude of the front steering target',
                                     unit='rad', low=0.0, high=1.2)
    lost_timeout: float = param(0.05, 'time without tape after which the vehicle stops and holds',
                                unit='s', low=0.0, high=5.0)
    resume_frames: int = param(3, 'consecutive frames with tape needed to resume after a stop',
                               unit='-', low=1, high=1000)
    log_period: float = param(0.01, 'period of the log records, counted on frame stamps', unit='s',
                              low=0.001, high=1.0)
    camera_height: float = facts.camera_height()
    look_ahead: float = facts.look_ahead()
    focal_px: float = facts.focal_px()
    cx: float = param(63.5, 'principal point column used until CameraInfo arrives', unit='px',
                      low=0.0, high=4096.0)
    cy: float = param(63.5, 'principal point row (the reference row) used until CameraInfo arrives',
                      unit='px', low=0.0, high=4096.0)
    image_width: int = param(128, 'expected image width until CameraInfo arrives', unit='px',
                             low=8, high=4096)
    image_height: int = param(128, 'expected image height until CameraInfo arrives', unit='px',
                              low=8, high=4096)
    detect: DetectParams = field(default_factory=DetectParams)
    inputs: InputParams = field(default_factory=InputParams)

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Cross-field rules: stripe width bounds ordered, principal point inside the image."""
        d = self.detect
        if d.min_stripe_px > d.max_stripe_px:
            raise ParameterError(f'detect.min_stripe_px ({d.min_stripe_px}) must not exceed '
                                 f'detect.max_stripe_px ({d.max_stripe_px})')
        if not (0.0 <= self.cx <= self.image_width - 1 and 0.0 <= self.cy <= self.image_height - 1):
            raise ParameterError(f'principal point ({self.cx}, {self.cy}) px must lie inside the '
                                 f'{self.image_width} x {self.image_height} image')
