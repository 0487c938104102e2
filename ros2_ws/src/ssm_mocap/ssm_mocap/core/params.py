"""Parameters of the ProReflex emulation (node ``mocap``), declared once with ``param()``.

The defaults model the paper's measurement chain: a Qualisys ProReflex at 240 samples/s,
error within +-0.2 mm, two reflective markers at the centres of the front and rear axles.
Marker offsets are body-frame positions relative to the CG (``base_link``), like a
rigid-body definition: front marker at ``(+vehicle.l_f, 0, marker_height)``, rear marker
at ``(-vehicle.l_r, 0, marker_height)``, the axle centres (the shared axle positions).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ssm_common import facts
from ssm_common.params import ParameterError, param


@dataclass(frozen=True)
class MocapParams:
    """Configuration of :class:`ssm_mocap.core.emulator.MocapEmulator` and the node."""

    sample_rate: int = param(
        240, 'Capture rate: sample n is taken at n / sample_rate seconds of sim time',
        unit='Hz', low=1, high=1000)
    marker_height: float = param(
        0.05, 'Height of both markers above the course plane', unit='m', low=-1.0, high=2.0)
    noise_sigma: float = param(
        6.667e-05, 'Standard deviation of the Gaussian measuring error per axis before '
        'truncation (0 turns the error off)', unit='m', low=0.0, high=0.01)
    noise_limit: float = param(
        2.0e-04, 'Largest measuring error per axis: the Gaussian is truncated (redrawn) '
        'beyond +-noise_limit', unit='m', low=1.0e-09, high=0.03)
    seed: int = param(
        0, 'Seed of numpy.random.default_rng for measuring error and occlusion', low=0)
    occlusion_probability: float = param(
        0.0, 'Probability per sample and marker that a visible marker starts a dropout '
        '(0 = never occluded)', low=0.0, high=1.0)
    occlusion_length: int = param(
        24, 'Length of one dropout: number of consecutive samples a marker stays occluded',
        unit='samples', low=1, high=1_000_000)
    volume_min: tuple[float, ...] = param(
        (-1.6, -1.1, -0.1), 'Lower corner (x, y, z) of the capture volume in frame mocap; '
        'a marker outside is lost (NaN)', unit='m')
    volume_max: tuple[float, ...] = param(
        (1.3, 1.1, 1.0), 'Upper corner (x, y, z) of the capture volume in frame mocap',
        unit='m')
    export_path: str = param(
        '', 'ProReflex-like tab-separated text file written during the run (empty = no file)')
    executor: str = param(
        'events', 'rclpy executor of the node (see ssm_common.spin; events is the faster)',
        choices=('single_threaded', 'events'))
    vehicle: facts.Axles = field(default_factory=facts.Axles)

    def check(self) -> None:
        """Cross-field rules: a 3-D capture box with positive extent, a sane truncation."""
        for name in ('volume_min', 'volume_max'):
            if len(getattr(self, name)) != 3:
                raise ParameterError(f'{name}: expected 3 numbers (x, y, z) [m], got '
                                     f'{list(getattr(self, name))!r}')
        for axis, lo, hi in zip('xyz', self.volume_min, self.volume_max):
            if not lo < hi:
                raise ParameterError(f'volume_min/volume_max: the {axis} range [{lo:g}, {hi:g}] m '
                                     f'is empty; volume_min must be below volume_max on every axis')
        if self.noise_sigma > 0.0 and self.noise_limit < self.noise_sigma:
            raise ParameterError(f'noise_limit: {self.noise_limit!r} is below noise_sigma '
                                 f'{self.noise_sigma!r}; allowed range is [noise_sigma, 0.03] m '
                                 f'(truncate at one sigma or more)')
