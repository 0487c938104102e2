"""Synthetic 1 kHz 128x128 mono8 camera on the sensor arm: pinhole model and renderer of the taped course."""
