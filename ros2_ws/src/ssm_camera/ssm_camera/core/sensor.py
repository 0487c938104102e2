"""Sensor imperfections applied to an ideal grey-level image: blur, gain, noise, quantisation.

Order follows the light: optical blur (Gaussian, ``blur_sigma`` [px]) on the scene, then the
sensor gain, then additive Gaussian read noise (``noise_sigma`` [DN]), then rounding and
clipping to 8 bit. All are off by default; with all off the renderer skips this module.
"""
from __future__ import annotations

import cv2
import numpy as np

from ssm_camera.core.params import CameraParams


class SensorEffects:
    """Blur, gain and noise of the camera, with a seeded noise generator.

    Noise for a frame comes from ``numpy.random.default_rng((seed, key))`` when the frame
    is given a key (its stamp [ns]), which makes every frame reproducible on its own; without
    a key it comes from one generator ``default_rng(seed)`` drawn in call order.
    """

    def __init__(self, params: CameraParams) -> None:
        self.gain = float(params.gain)
        self.noise_sigma = float(params.noise_sigma)
        self.blur_sigma = float(params.blur_sigma)
        self.seed = int(params.seed)
        self.active = params.sensor_effects_on
        self._rng = np.random.default_rng(self.seed)

    def apply(self, scene: np.ndarray, key: int | None = None) -> np.ndarray:
        """Turn an ideal float32 grey-level image [DN] into the 8-bit sensor output."""
        img = scene
        if self.blur_sigma > 0.0:
            img = cv2.GaussianBlur(img, (0, 0), sigmaX=self.blur_sigma, sigmaY=self.blur_sigma,
                                   borderType=cv2.BORDER_REPLICATE)
        if self.gain != 1.0:
            img = img * np.float32(self.gain)
        if self.noise_sigma > 0.0:
            rng = self._rng if key is None else np.random.default_rng((self.seed, int(key)))
            img = img + rng.standard_normal(img.shape, dtype=np.float32) * np.float32(self.noise_sigma)
        out = np.rint(img)
        np.clip(out, 0.0, 255.0, out=out)
        return out.astype(np.uint8)
