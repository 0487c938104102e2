"""Exceptions of the controller core. Each message says what was wrong and what to do."""
from __future__ import annotations


class ControllerError(Exception):
    """Base of every error raised by ``ssm_controller.core``."""


class ImageError(ControllerError):
    """A camera frame cannot be used for tape detection."""


class EmptyImageError(ImageError):
    """The frame has no pixels (or is not a numpy array at all)."""


class ImageShapeError(ImageError):
    """The frame is not a single-channel image of the size the camera info announced."""


class ImageDtypeError(ImageError):
    """The frame is not 8-bit unsigned (mono8)."""


class IntrinsicsError(ControllerError):
    """Camera intrinsics (from CameraInfo or parameters) are unusable."""


class StampError(ControllerError):
    """A frame stamp is negative, not an integer number of ns, or not after the previous one."""


class MeasurementError(ControllerError):
    """A measured arm or steering angle is not a finite number."""
