"""Design-space sweeps of ssm-sim (see docs/SWEEPS.md)."""
