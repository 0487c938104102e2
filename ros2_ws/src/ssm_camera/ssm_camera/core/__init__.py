"""ROS-free core of the camera: pinhole model on the sensor arm and renderer of the course.

Nothing here imports rclpy. ``CameraModel`` (``camera``) holds intrinsics, mounting,
projection and the per-pixel floor rays; ``Renderer`` (``render``) draws 128 x 128 mono8
frames; ``SensorEffects`` (``sensor``) adds optional blur, gain and noise;
``CameraParams`` (``params``) are the node's parameters. Errors derive from ``CameraError``.
"""
