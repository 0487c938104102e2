"""Cheap reads of serialized (CDR) ROS 2 messages without deserialising them.

A serialized message starts with the 4-byte CDR encapsulation header (``00 01 00 00`` for
little-endian CDR). A message whose first field is ``std_msgs/Header`` (or a
``rosgraph_msgs/Clock``, whose only field is a ``builtin_interfaces/Time``) then has its stamp
at bytes 4..12: ``int32 sec`` then ``uint32 nanosec``, in the byte order the header names.
"""
from __future__ import annotations

import struct

from ssm_tools.errors import BagCorruptError

_LE = struct.Struct('<iI')
_BE = struct.Struct('>iI')
NS_PER_S = 1_000_000_000


def stamp_ns(data: bytes | memoryview) -> int:
    """Stamp [ns] of a serialized message that starts with a Header or a Time.

    Raises:
        BagCorruptError: fewer than 12 bytes, or an encapsulation that is not plain CDR.
    """
    if len(data) < 12:
        raise BagCorruptError(f'serialized message of {len(data)} bytes is too short for a stamp')
    kind = data[1]
    if data[0] != 0 or kind not in (0, 1):
        raise BagCorruptError(f'unknown CDR encapsulation {bytes(data[:2]).hex()}')
    sec, nsec = (_LE if kind == 1 else _BE).unpack_from(data, 4)
    return sec * NS_PER_S + nsec
