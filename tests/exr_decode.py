#!/usr/bin/env python3
"""exr_decode.py A.exr B.pfm - decode an OpenEXR file independently of glint
(python's zlib and struct, and the OpenEXR file-layout document only) and
compare its pixels with a PFM of the same image.

Reads a single-part scanline file: the magic number and version, the header's
attributes (channels B, G, R of one pixel type, compression NONE or ZIP,
dataWindow), the offset table, and every block (uncompressed, or ZIP: zlib,
then the predictor and the even/odd byte split undone). Float pixels must
equal the PFM's bit for bit; half pixels must be the PFM's value rounded to
the nearest half (ties to even, past 65504 to infinity), as struct's 'e'
format rounds. Prints one line; exits 0 when every pixel agrees."""
import math
import struct
import sys
import zlib

from imgcmp import read_pfm


def fail(msg):
    print("exr_decode: " + msg)
    sys.exit(1)


def read_exr(path):
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01" or data[4] != 2 or data[5:8] != b"\0\0\0":
        fail("%s: not a version-2 single-part scanline EXR" % path)
    pos, attrs = 8, {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        tend = data.index(b"\0", end + 1)
        typ = data[end + 1:tend].decode()
        (size,) = struct.unpack("<i", data[tend + 1:tend + 5])
        attrs[name] = (typ, data[tend + 5:tend + 5 + size])
        pos = tend + 5 + size
    pos += 1
    for need in ("channels", "compression", "dataWindow", "displayWindow", "lineOrder",
                 "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth"):
        if need not in attrs:
            fail("%s: header lacks %s" % (path, need))
    chl, channels = attrs["channels"][1], []
    p = 0
    while chl[p] != 0:
        end = chl.index(b"\0", p)
        ptype, _, xs, ys = struct.unpack("<iiii", chl[end + 1:end + 17])
        channels.append((chl[p:end].decode(), ptype, xs, ys))
        p = end + 17
    if [c[0] for c in channels] != ["B", "G", "R"] or len({c[1] for c in channels}) != 1:
        fail("%s: channels %s, want B, G, R of one type" % (path, channels))
    ptype = channels[0][1]
    if ptype not in (1, 2) or any(c[2:] != (1, 1) for c in channels):
        fail("%s: pixel type %d or sampling not supported here" % (path, ptype))
    comp = attrs["compression"][1][0]
    if comp not in (0, 3):
        fail("%s: compression %d (want NONE 0 or ZIP 3)" % (path, comp))
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"][1])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    lines = 16 if comp == 3 else 1
    nblocks = (h + lines - 1) // lines
    offsets = struct.unpack("<%dQ" % nblocks, data[pos:pos + 8 * nblocks])
    bps = 2 if ptype == 1 else 4
    fmt = "<%d%s" % (w, "e" if ptype == 1 else "f")
    rgb = [0.0] * (3 * w * h)
    for b, off in enumerate(offsets):
        y, size = struct.unpack("<ii", data[off:off + 8])
        if y != y0 + b * lines:
            fail("%s: block %d starts at line %d" % (path, b, y))
        n = min(lines, h - b * lines)
        raw_size = n * 3 * w * bps
        body = data[off + 8:off + 8 + size]
        if comp == 3 and size < raw_size:
            t = bytearray(zlib.decompress(body))
            for i in range(1, len(t)):
                t[i] = (t[i - 1] + t[i] - 128) & 0xFF
            half = (len(t) + 1) // 2
            raw = bytearray(len(t))
            raw[0::2], raw[1::2] = t[:half], t[half:]
            body = bytes(raw)
        if len(body) != raw_size:
            fail("%s: block %d holds %d bytes, want %d" % (path, b, len(body), raw_size))
        for k in range(n):
            for c in range(3):
                at = (k * 3 + c) * w * bps
                vals = struct.unpack(fmt, body[at:at + w * bps])
                yy = b * lines + k
                for x, v in enumerate(vals):
                    rgb[3 * (yy * w + x) + (2 - c)] = v
    return w, h, ptype, rgb


def as_half(v):
    if math.isnan(v):
        return v
    try:
        return struct.unpack("<e", struct.pack("<e", v))[0]
    except OverflowError:
        return math.copysign(math.inf, v)


def main(argv):
    if len(argv) != 3:
        fail("usage: exr_decode.py A.exr B.pfm")
    w, h, ptype, rgb = read_exr(argv[1])
    pw, ph, ref = read_pfm(argv[2])
    if (w, h) != (pw, ph):
        fail("%dx%d against the PFM's %dx%d" % (w, h, pw, ph))
    bad = 0
    for a, r in zip(rgb, ref):
        want = as_half(r) if ptype == 1 else r
        same = (math.isnan(a) and math.isnan(want)) or a == want
        bad += not same
    if bad:
        fail("%d of %d values differ" % (bad, len(rgb)))
    print("exr_decode: ok %dx%d %s, every value as the PFM's" % (w, h, "half" if ptype == 1 else "float"))


if __name__ == "__main__":
    main(sys.argv)
