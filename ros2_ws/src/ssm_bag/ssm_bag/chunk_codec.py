"""How a chunk's records become the bytes of an MCAP Chunk record: compression and CRC-32.

``encoder(name)`` gives the MCAP compression string and a function that turns a chunk's
records, kept as a list of ``bytes`` parts (``ssm_bag.chunks._OpenChunk``), into the
chunk's ``data`` and its ``uncompressed_crc``:

* ``zstd`` (the recorder's default) streams a chunk of large parts (the camera's: a
  31-byte record head, then a 16 kB frame): the parts go one by one to a streaming
  compressor told the total size first, and the CRC is updated part by part, so the 1 MiB
  of records is never joined into a fresh buffer. The frame is the same, byte for byte, as
  one-shot ``ZstdCompressor.compress`` of the joined records (zstd writes the content size
  into its header in both cases; a test checks it). A chunk of many small parts (the main
  stream: ~1100 parts of 30-300 B per 64 steps) is joined and compressed at once, which
  costs half as much as a compressor call per part.
* ``lz4`` and ``none`` join the parts (``none`` writes the joined records as they are).

``crc32`` is zlib's CRC-32 (the one MCAP uses), computed by ``zlib-ng``, which does it with
the CPU's carry-less multiply: 0.07 ms per MiB against 0.47 ms for the standard library's
``zlib.crc32`` (2-core AMD EPYC, 2026-12-18). The writer and the readers of this package use
it (repair leaves the check of a damaged file's chunks to mcap's reader).

Measured by feeding ``RecorderCore`` a 12 s high-speed bag's 76 082 messages, with the
chunk writes timed in the flush thread (three alternating runs each, 17:20 UTC, `uptime`
load < 1): a camera chunk took 1.05-1.41 ms of CPU joined, compressed and checked with
``zlib.crc32``, 0.85-0.93 ms with this module; a main-stream chunk 0.23-0.31 ms and 0.20;
the flush thread 21-28 us per sim ms and 17-19.
"""
from __future__ import annotations

from typing import Callable

from zlib_ng import zlib_ng

COMPRESSIONS = ('none', 'zstd', 'lz4')
#: zstd level of the chunks: 1 compresses the mostly black camera frames ~25x at a few
#: ms per MB (level 3, zstd's default, gains a few % for about twice the CPU)
ZSTD_LEVEL = 1

#: mean part size [B] from which zstd compresses a chunk part by part instead of joining it
#: first: the camera's chunks (a 31-byte head, a 16 kB frame) are streamed; the main
#: stream's (~1100 parts of 30-300 B per 64 steps) took twice as long streamed
STREAM_MIN_PART = 2048
#: a chunk's records as ``bytes`` parts, and their total size [B] -> (chunk data, CRC-32)
Encoder = Callable[[list[bytes], int], tuple[bytes, int]]


def crc32(data: bytes | memoryview, value: int = 0) -> int:
    """CRC-32 of ``data``, continuing from ``value`` (the same result as ``zlib.crc32``)."""
    return zlib_ng.crc32(data, value)


def _joined(parts: list[bytes]) -> tuple[bytes, int]:
    """The parts joined, and their CRC-32."""
    raw = b''.join(parts)
    return raw, zlib_ng.crc32(raw)


def encoder(name: str) -> tuple[str, Encoder]:
    """The MCAP compression string and the encoder of ``name`` (one of ``COMPRESSIONS``).

    Raises:
        ValueError: ``name`` is not one of ``COMPRESSIONS``.
    """
    if name == 'zstd':
        import zstandard
        compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL)
        compress = compressor.compress

        def zstd(parts: list[bytes], size: int) -> tuple[bytes, int]:
            if size < STREAM_MIN_PART * len(parts):  # many small parts: one join is cheaper
                raw, crc = _joined(parts)
                return compress(raw), crc
            stream = compressor.compressobj(size=size)
            feed = stream.compress
            out = []
            crc = 0
            for part in parts:
                crc = zlib_ng.crc32(part, crc)
                piece = feed(part)
                if piece:
                    out.append(piece)
            out.append(stream.flush())
            return (out[0] if len(out) == 1 else b''.join(out)), crc
        return 'zstd', zstd
    if name == 'lz4':
        import lz4.frame

        def lz4_frame(parts: list[bytes], size: int) -> tuple[bytes, int]:
            raw, crc = _joined(parts)
            return lz4.frame.compress(raw), crc
        return 'lz4', lz4_frame
    if name == 'none':
        return '', lambda parts, size: _joined(parts)
    raise ValueError(f'compression {name!r} is not one of {", ".join(COMPRESSIONS)}')
