"""Shared ROS glue for ssm-sim: parameters declared from typed dataclasses, named-scalar messages, stamps, QoS profiles. Depends on nothing simulated."""
