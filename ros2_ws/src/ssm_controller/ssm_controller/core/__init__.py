"""ROS-free core of the controller: tape detection and the SSM law.

Depends only on numpy and OpenCV, nothing simulated: the same core drives a real robot
whose camera publishes the same mono8 image topic. ``TapeDetector`` (``detect``) finds the
tape, ``geometry`` turns its pixel offset into a floor bearing, ``SsmController`` (``law``)
computes arm, steering and drive commands with the tape-lost supervisor (``supervisor``)
and the 10 ms log records (``record``). Errors derive from ``ControllerError``.
"""
