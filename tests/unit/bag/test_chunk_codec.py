"""Chunk compression and CRC (ssm_bag.chunk_codec) against the one-shot library calls."""
import zlib

import lz4.frame
import numpy as np
import pytest
import zstandard

from ssm_bag.chunk_codec import COMPRESSIONS, ZSTD_LEVEL, crc32, encoder


def _parts(n_frames: int = 70, seed: int = 3) -> list[bytes]:
    """Records shaped like a camera chunk's: a 31-byte head, then a mostly black frame."""
    rng = np.random.default_rng(seed)
    parts = []
    for k in range(n_frames):
        frame = np.zeros(128 * 128, np.uint8)
        frame[rng.integers(0, frame.size, 300)] = 255
        parts.append(k.to_bytes(4, 'little') * 7 + b'\x05\x00\x00')
        parts.append(frame.tobytes())
    return parts


def test_crc32_is_zlibs():
    data = np.random.default_rng(1).integers(0, 256, 100_003, np.uint8).tobytes()
    assert crc32(data) == zlib.crc32(data)
    assert crc32(data[50:], crc32(data[:50])) == zlib.crc32(data)
    assert crc32(b'') == 0


@pytest.mark.parametrize('name', COMPRESSIONS)
def test_each_encoder_gives_the_one_shot_bytes_and_crc(name):
    parts = _parts()
    raw = b''.join(parts)
    mcap_name, encode = encoder(name)
    data, crc = encode(parts, len(raw))
    assert crc == zlib.crc32(raw)
    if name == 'zstd':
        # streamed part by part, the same frame as compressing the joined records at once,
        # with the content size in its header (readers that pass no size still decompress)
        assert mcap_name == 'zstd'
        assert data == zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(raw)
        assert zstandard.decompress(data) == raw
        assert zstandard.frame_content_size(data) == len(raw)
    elif name == 'lz4':
        assert mcap_name == 'lz4' and lz4.frame.decompress(data) == raw
    else:
        assert mcap_name == '' and data == raw


def test_zstd_chunk_of_small_parts_is_the_one_shot_frame_too():
    # the main stream's chunks (many small records) take the joined path: same bytes
    parts = [bytes([k % 7]) * (30 + k % 50) for k in range(1100)]
    raw = b''.join(parts)
    data, crc = encoder('zstd')[1](parts, len(raw))
    assert data == zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(raw)
    assert crc == zlib.crc32(raw)


def test_zstd_encoder_handles_one_part_and_empty_parts():
    _, encode = encoder('zstd')
    for parts in ([b'x' * 5000], [b'', b'abc', b''], [b'']):
        raw = b''.join(parts)
        data, crc = encode(parts, len(raw))
        assert zstandard.ZstdDecompressor().decompress(data, max_output_size=8192) == raw
        assert crc == zlib.crc32(raw)


def test_unknown_compression_names_the_choices():
    with pytest.raises(ValueError, match='none, zstd, lz4'):
        encoder('gzip')
