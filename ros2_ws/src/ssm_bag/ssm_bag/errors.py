"""Exceptions of ssm_tools' bag handling: one base (``BagError``), specific subclasses.

Every error about a bag that ``scripts/bag repair`` can fix says so in its message, so a
user who meets it in their own script knows the next command to run.
"""
from __future__ import annotations

from pathlib import Path


class BagError(Exception):
    """Base of every error raised by ssm_tools about reading, writing or repairing a bag."""


def repair_hint(path: Path | str) -> str:
    """The command that repairs the bag directory ``path``."""
    return f'run `scripts/bag repair {path}` to recover what is readable'


class BagNotFoundError(BagError):
    """The path is not a bag directory (nothing there, or no .mcap file in it)."""


class MetadataMissingError(BagError):
    """The bag directory has a .mcap file but no metadata.yaml (recorder was killed)."""


class MetadataInvalidError(BagError):
    """metadata.yaml is unreadable or disagrees with the .mcap file beside it."""


class BagTruncatedError(BagError):
    """The .mcap file ends early: no footer magic, or a record runs past the end."""


class SummaryMissingError(BagError):
    """The .mcap file has a footer but no summary section (no index, no statistics)."""


class BagCorruptError(BagError):
    """A record of the .mcap file cannot be decoded (bad CRC, bad length, bad opcode)."""


class TopicNotFoundError(BagError, KeyError):
    """A topic asked for is not in the bag; the message lists the topics that are."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ''


class BagWriteError(BagError):
    """The bag cannot be written (output exists, disk error, writer already closed)."""


class RepairError(BagError):
    """Nothing could be recovered from a damaged bag (not even the MCAP header)."""
