"""Read back the PNGs skelcsp writes (8-bit RGB, filter 0 on every row), checking chunk CRCs."""

import struct
import zlib

import numpy as np


def read_png(path) -> np.ndarray:
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    i, idat, size = 8, b"", None
    kinds = []
    while i < len(data):
        (n,) = struct.unpack(">I", data[i:i + 4])
        kind, body = data[i + 4:i + 8], data[i + 8:i + 8 + n]
        (crc,) = struct.unpack(">I", data[i + 8 + n:i + 12 + n])
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == crc, f"bad CRC in {kind!r}"
        kinds.append(kind)
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2), "expected 8-bit RGB"
            size = (w, h)
        elif kind == b"IDAT":
            idat += body
        i += 12 + n
    assert kinds[0] == b"IHDR" and kinds[-1] == b"IEND"
    w, h = size
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, w * 3 + 1)
    assert (raw[:, 0] == 0).all(), "only filter type 0 is written"
    return raw[:, 1:].reshape(h, w, 3)


def difference(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels that differ noticeably."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 24).mean())
