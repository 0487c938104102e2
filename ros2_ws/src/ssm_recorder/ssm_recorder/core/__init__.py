"""ROS-free core of the recorder: ``RecorderParams`` (``params``) and ``RecorderCore`` (``recorder``)."""
from ssm_recorder.core.params import RecorderParams
from ssm_recorder.core.recorder import RecorderCore

__all__ = ['RecorderCore', 'RecorderParams']
