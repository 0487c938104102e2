"""Exceptions of the camera core. Each message says what was wrong and what to do."""
from __future__ import annotations


class CameraError(Exception):
    """Base of every error raised by ``ssm_camera.core``."""


class InvalidPoseError(CameraError):
    """A vehicle pose or arm angle given to the camera is not a finite number."""


class InvalidPointsError(CameraError):
    """Points handed to ``CameraModel.project`` are not an N x 3 array of finite numbers."""
