"""Cheap reads of serialized (CDR) ROS 2 messages without deserialising them.

A serialized message starts with the 4-byte CDR encapsulation header (``00 01 00 00`` for
little-endian CDR). A message whose first field is ``std_msgs/Header`` (or a
``rosgraph_msgs/Clock``, whose only field is a ``builtin_interfaces/Time``) then has its stamp
at bytes 4..12: ``int32 sec`` then ``uint32 nanosec``, in the byte order the header names.
"""
from __future__ import annotations

from ssm_common import raw_cdr
from ssm_bag.errors import BagCorruptError


def stamp_ns(data: bytes | memoryview) -> int:
    """Stamp [ns] of a serialized message that starts with a Header or a Time.

    Raises:
        BagCorruptError: fewer than 12 bytes, or an encapsulation that is not plain CDR.
    """
    try:
        return raw_cdr.clock_ns(data)  # the one stamp reader of the project (the nodes' too)
    except raw_cdr.CdrDecodeError as exc:
        raise BagCorruptError(str(exc)) from None
