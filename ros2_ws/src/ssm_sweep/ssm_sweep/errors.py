"""Exceptions of ssm_sweep: one base, a subclass per kind of problem."""
from __future__ import annotations


class SweepError(Exception):
    """Base of every sweep error."""


class SpecError(SweepError, ValueError):
    """The sweep spec is invalid (unknown key, value out of range, empty axis, too many
    points); the message names the key and the allowed values. Nothing has started."""


class EngineError(SweepError):
    """The Dask engine cannot run the sweep (scheduler unreachable, no workers)."""
