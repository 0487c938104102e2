"""ROS-free parts of the live view: parameters and decimation."""
