"""Exceptions of the ProReflex emulation core: one base, one subclass per kind of failure."""
from __future__ import annotations


class MocapError(Exception):
    """Base of every error raised by ``ssm_mocap.core``."""


class NonFiniteStateError(MocapError):
    """A vehicle state holds NaN or inf; the state is refused and the emulator is unchanged."""


class StampOrderError(MocapError):
    """A vehicle state is not newer than the previous one; the state is refused."""


class ExportError(MocapError):
    """The ProReflex-like text file cannot be written (bad path, full disk, closed file)."""
