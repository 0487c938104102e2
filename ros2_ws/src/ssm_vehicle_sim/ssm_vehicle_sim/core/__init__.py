"""ROS-free core of the plant: course, tyres, friction, motor, actuators, dynamics, integrator.

Nothing under ``ssm_vehicle_sim.core`` imports rclpy; scripts and other packages use it
directly (for example ``ssm_vehicle_sim.core.course`` in the analysis).
"""
