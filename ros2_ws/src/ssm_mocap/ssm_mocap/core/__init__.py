"""ROS-free core of the ProReflex emulation: parameters, emulator, capture-file export.

Imports numpy and ``ssm_common.params`` only (no rclpy), so the headless loop and the
analysis scripts can use it directly.
"""
from ssm_mocap.core.emulator import (MARKER_NAMES, MarkerSample, MarkerStatus, MocapEmulator,
                                     sample_stamp_ns, samples_up_to, truncated_sigma)
from ssm_mocap.core.errors import ExportError, MocapError, NonFiniteStateError, StampOrderError
from ssm_mocap.core.export import TsvExporter
from ssm_mocap.core.params import MocapParams

__all__ = [
    'MARKER_NAMES', 'MarkerSample', 'MarkerStatus', 'MocapEmulator', 'sample_stamp_ns',
    'samples_up_to', 'truncated_sigma', 'ExportError', 'MocapError', 'NonFiniteStateError',
    'StampOrderError', 'TsvExporter', 'MocapParams',
]
