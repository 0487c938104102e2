"""Qualisys ProReflex emulation: 240 Hz positions of the front and rear axle markers with measuring noise and occlusion."""
