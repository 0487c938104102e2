"""Parameters of the camera node (``camera: ros__parameters:``), see docs/CAMERA_AND_CONTROL.md.

Optics defaults: camera 0.12 m above the floor on the arm's pan axis at the front axle,
tilted down by atan(h / L) = 28.07 deg so the optical axis meets the floor at the arm
length L = 0.225 m ahead; focal length 150 px (8.7 mm on the 7.4 mm / 128 px side of the
chip), which shows the 0.02 m tape 11.8 px wide on the centre row and +-25.8 deg of bearing
across it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ssm_common import facts
from ssm_common.params import ParameterError, param
from ssm_vehicle_sim.core.params import CourseParams

IMAGE_SIZE = 128
"""Width and height of the sensor [px] (128 x 128, 8 bit, 1 kHz)."""


@dataclass(frozen=True)
class CameraParams:
    """Mounting, lens, sensor levels and sensor imperfections of the arm camera.

    ``course`` is the plant's parameter group (same names, ``course.*``), so a scenario
    file sets the course, tape gaps included, once under ``/**`` for plant and camera.
    """

    camera_height: float = facts.camera_height()
    look_ahead: float = facts.look_ahead()
    focal_px: float = facts.focal_px()
    image_size: int = param(IMAGE_SIZE, 'width and height of the image, fixed by the sensor', unit='px',
                            low=IMAGE_SIZE, high=IMAGE_SIZE)
    background_level: int = param(20, 'grey level of the black floor', unit='DN', low=0, high=255)
    tape_level: int = param(230, 'grey level of the white tape', unit='DN', low=0, high=255)
    gain: float = param(1.0, 'sensor gain applied to the grey levels (1 = off)', unit='-',
                        low=0.0, high=8.0)
    noise_sigma: float = param(0.0, 'standard deviation of additive Gaussian sensor noise (0 = off)',
                               unit='DN', low=0.0, high=100.0)
    blur_sigma: float = param(0.0, 'standard deviation of the Gaussian optical blur (0 = off)',
                              unit='px', low=0.0, high=10.0)
    seed: int = param(0, 'seed of the sensor noise generator', unit='-', low=0, high=2 ** 31 - 1)
    input_depth: int = param(1000, 'history depth of the odometry and joint_states subscriptions: '
                             '1000 renders every state (lockstep), 1 only the newest (realtime: '
                             'a camera exposes the present, not a backlog)', low=1, high=1000)
    frame_id: str = param('camera_optical', 'frame id of the image and camera_info (REP-103 optical)')
    vehicle: facts.FrontAxle = field(default_factory=facts.FrontAxle)
    course: CourseParams = field(default_factory=CourseParams)

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Cross-field rule: white tape on a darker floor (the course checks itself)."""
        if self.tape_level <= self.background_level:
            raise ParameterError(f'tape_level ({self.tape_level}) must be brighter than '
                                 f'background_level ({self.background_level}): white tape on black')

    @property
    def sensor_effects_on(self) -> bool:
        """True when gain, noise or blur changes the ideal rendering."""
        return self.gain != 1.0 or self.noise_sigma > 0.0 or self.blur_sigma > 0.0
