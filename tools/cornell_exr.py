#!/usr/bin/env python3
"""Minimal OpenEXR reading and writing for the Cornell box tools (standard library only).

Reads single-part scanline images with NONE, ZIPS or ZIP compression and HALF or FLOAT
channels R, G, B (what utah's EXR writer and tools/cornell_mitsuba.py write); writes RGB
half floats with ZIP compression (16 lines a chunk).  Pixels are a flat list of floats,
R G B per pixel, row 0 (the top) first.
"""
import struct
import zlib

MAGIC = 20000630
HALF, FLOAT = 1, 2
NONE, ZIPS, ZIP = 0, 2, 3


def _attr(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def _predict(raw):
    """EXR's ZIP pre-pass: interleave the bytes' halves, then difference them."""
    n = len(raw)
    t = bytearray(n)
    half = (n + 1) // 2
    t[:half] = raw[0::2]
    t[half:] = raw[1::2]
    out = bytearray(n)
    prev = t[0] if n else 0
    if n:
        out[0] = t[0]
    for i in range(1, n):
        out[i] = (t[i] - prev + 128) & 0xFF
        prev = t[i]
    return bytes(out)


def _unpredict(data):
    n = len(data)
    t = bytearray(data)
    for i in range(1, n):
        t[i] = (t[i - 1] + t[i] - 128) & 0xFF
    out = bytearray(n)
    half = (n + 1) // 2
    out[0::2] = t[:half]
    out[1::2] = t[half:]
    return bytes(out)


def write_exr(path, width, height, pixels):
    """Write RGB half floats, ZIP compressed; pixels as in the module doc."""
    chans = b"".join(c + b"\0" + struct.pack("<iB3xii", HALF, 0, 1, 1) for c in (b"B", b"G", b"R"))
    box = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    head = struct.pack("<ii", MAGIC, 2)
    head += _attr("channels", "chlist", chans + b"\0")
    head += _attr("compression", "compression", bytes([ZIP]))
    head += _attr("dataWindow", "box2i", box) + _attr("displayWindow", "box2i", box)
    head += _attr("lineOrder", "lineOrder", b"\0")
    head += _attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
    head += _attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
    head += _attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0"
    chunks = []
    for y0 in range(0, height, 16):
        raw = bytearray()
        for y in range(y0, min(y0 + 16, height)):
            row = pixels[3 * width * y: 3 * width * (y + 1)]
            for c in (2, 1, 0):                      # channels sorted: B, G, R
                raw += struct.pack("<%de" % width, *row[c::3])
        data = zlib.compress(_predict(bytes(raw)), 9)
        if len(data) >= len(raw):
            data = bytes(raw)
        chunks.append(struct.pack("<ii", y0, len(data)) + data)
    offset = len(head) + 8 * len(chunks)
    table = b""
    for ch in chunks:
        table += struct.pack("<Q", offset)
        offset += len(ch)
    with open(path, "wb") as f:
        f.write(head + table + b"".join(chunks))


def _header(buf):
    if struct.unpack_from("<i", buf, 0)[0] != MAGIC:
        raise ValueError("not an OpenEXR file")
    if struct.unpack_from("<i", buf, 4)[0] & ~0xFF:
        raise ValueError("only single-part scanline OpenEXR files are read")
    pos, attrs = 8, {}
    while buf[pos] != 0:
        end = buf.index(b"\0", pos)
        name = buf[pos:end].decode()
        tend = buf.index(b"\0", end + 1)
        size = struct.unpack_from("<i", buf, tend + 1)[0]
        attrs[name] = buf[tend + 5: tend + 5 + size]
        pos = tend + 5 + size
    return attrs, pos + 1


def _channels(chlist):
    chans, pos = [], 0
    while chlist[pos] != 0:
        end = chlist.index(b"\0", pos)
        kind = struct.unpack_from("<i", chlist, end + 1)[0]
        chans.append((chlist[pos:end].decode(), kind))
        pos = end + 17
    return chans


def read_exr(path):
    """(width, height, pixels) of an RGB(A) scanline EXR; see the module doc."""
    with open(path, "rb") as f:
        buf = f.read()
    attrs, pos = _header(buf)
    chans = _channels(attrs["channels"])
    comp = attrs["compression"][0]
    if comp not in (NONE, ZIPS, ZIP):
        raise ValueError("%s: compression %d is not read here" % (path, comp))
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    lines = {NONE: 1, ZIPS: 1, ZIP: 16}[comp]
    nchunks = (h + lines - 1) // lines
    offsets = struct.unpack_from("<%dQ" % nchunks, buf, pos)
    pixels = [0.0] * (3 * w * h)
    slot = {"R": 0, "G": 1, "B": 2}
    for off in offsets:
        y, size = struct.unpack_from("<ii", buf, off)
        data = buf[off + 8: off + 8 + size]
        n = min(lines, y1 + 1 - y)
        raw_size = n * w * sum(2 if k == HALF else 4 for _, k in chans)
        if comp != NONE and size < raw_size:
            data = _unpredict(zlib.decompress(data))
        p = 0
        for row in range(y - y0, y - y0 + n):
            for name, kind in chans:
                fmt, step = ("<%de" % w, 2) if kind == HALF else ("<%df" % w, 4)
                if kind not in (HALF, FLOAT):
                    raise ValueError("%s: channel %s is not half or float" % (path, name))
                vals = struct.unpack_from(fmt, data, p)
                p += step * w
                if name in slot:
                    base = 3 * w * row + slot[name]
                    pixels[base: base + 3 * w: 3] = vals
    return w, h, pixels
