"""Reads the OpenEXR files dtvr writes (scanline, ZIP compression, float channels) into a
numpy array [height, width, 4] RGBA, for benches that compare dtvr's linear images with
another renderer's (bench/peer_bench.py). Debian's Python has no OpenEXR module; this
covers only what host/io/image_encode.cpp's encode_exr produces and refuses the rest.
"""
import struct
import zlib

import numpy as np

_ZIP = 3            # compression attribute: ZIP_COMPRESSION, 16 scanlines a block
_LINES = 16
_FLOAT = 2          # channel pixel type


def _attributes(data):
    """Header attributes as {name: (type, bytes)} and the offset just past the header."""
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("not an OpenEXR file")
    pos, attrs = 8, {}
    while data[pos] != 0:
        name_end = data.index(b"\0", pos)
        type_end = data.index(b"\0", name_end + 1)
        size = struct.unpack_from("<i", data, type_end + 1)[0]
        value = data[type_end + 5:type_end + 5 + size]
        attrs[data[pos:name_end].decode()] = (data[name_end + 1:type_end].decode(), value)
        pos = type_end + 5 + size
    return attrs, pos + 1


def _channels(chlist):
    names, pos = [], 0
    while chlist[pos] != 0:
        end = chlist.index(b"\0", pos)
        if struct.unpack_from("<i", chlist, end + 1)[0] != _FLOAT:
            raise ValueError("only float channels are supported")
        names.append(chlist[pos:end].decode())
        pos = end + 17
    return names


def _unzip(block):
    """zlib, then OpenEXR's byte predictor, then its two-half interleave undone."""
    t = np.frombuffer(zlib.decompress(block), np.uint8)
    t = ((np.cumsum(t.astype(np.int64) - 128) + 128) & 0xFF).astype(np.uint8)
    out = np.empty_like(t)
    half = (len(t) + 1) // 2
    out[0::2], out[1::2] = t[:half], t[half:]
    return out


def read_exr(path):
    with open(path, "rb") as f:
        data = f.read()
    attrs, pos = _attributes(data)
    if attrs["compression"][1][0] != _ZIP:
        raise ValueError(f"{path}: only ZIP compression is supported")
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"][1])
    width, height = x1 - x0 + 1, y1 - y0 + 1
    names = _channels(attrs["channels"][1])
    blocks = (height + _LINES - 1) // _LINES
    offsets = struct.unpack_from(f"<{blocks}Q", data, pos)
    image = np.zeros((height, width, len(names)), np.float32)
    for off in offsets:
        y, size = struct.unpack_from("<ii", data, off)
        lines = min(_LINES, y1 + 1 - y)
        raw = data[off + 8:off + 8 + size]
        # A block stored uncompressed when zip would not shrink it.
        buf = raw if size == lines * width * 4 * len(names) else _unzip(raw)
        px = np.frombuffer(bytes(buf), "<f4").reshape(lines, len(names), width)
        image[y - y0:y - y0 + lines] = px.transpose(0, 2, 1)
    order = [names.index(c) for c in "RGBA"]
    return image[:, :, order]
