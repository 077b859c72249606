#!/usr/bin/env python3
"""png_decode.py A.png B.ppm - decode a PNG independently of glint (zlib and
the PNG spec only) and compare its pixels with a binary PPM (P6, maxval 255).

Checks: signature, every chunk's CRC-32, IHDR (8-bit RGB, no interlace),
chunk order (IHDR first, IDAT contiguous, IEND last), the zlib stream (its
Adler-32 is checked by zlib), all five scanline filters. Prints one line and
exits 0 when the pixels are identical, 1 otherwise."""
import struct
import sys

from imgcmp import read_ppm  # one PPM reader for every test script
import zlib


def fail(msg):
    print("png_decode: " + msg)
    sys.exit(1)


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("%s: bad signature" % path)
    pos, chunks = 8, []
    while pos < len(data):
        if pos + 8 > len(data):
            fail("%s: truncated chunk header" % path)
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            fail("%s: truncated %r chunk" % (path, typ))
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(typ + body) & 0xFFFFFFFF != crc:
            fail("%s: CRC mismatch in %r chunk" % (path, typ))
        chunks.append((typ, body))
        pos += 12 + n
        if typ == b"IEND":
            break
    if pos != len(data):
        fail("%s: %d bytes after IEND" % (path, len(data) - pos))
    types = [t for t, _ in chunks]
    if types[0] != b"IHDR" or types[-1] != b"IEND":
        fail("%s: chunk order %r" % (path, types))
    idat = [i for i, t in enumerate(types) if t == b"IDAT"]
    if not idat or idat != list(range(idat[0], idat[-1] + 1)):
        fail("%s: IDAT chunks missing or not contiguous" % path)
    w, h, depth, ctype, comp, filt, inter = struct.unpack(">IIBBBBB", chunks[0][1])
    if (depth, ctype, comp, filt, inter) != (8, 2, 0, 0, 0):
        fail("%s: IHDR not 8-bit RGB: %r" % (path, (depth, ctype, comp, filt, inter)))
    raw = zlib.decompress(b"".join(chunks[i][1] for i in idat))
    stride = 3 * w
    if len(raw) != h * (stride + 1):
        fail("%s: %d bytes of scanlines, want %d" % (path, len(raw), h * (stride + 1)))
    out = bytearray(h * stride)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b = prev[i]
            c = prev[i - 3] if i >= 3 else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            else:
                fail("%s: row %d: filter type %d" % (path, y, f))
            line[i] = (line[i] + p) & 0xFF
        out[y * stride:(y + 1) * stride] = line
        prev = line
    srgb = b"sRGB" in types
    return w, h, bytes(out), srgb, len(idat)


def main():
    if len(sys.argv) != 3:
        fail("usage: png_decode.py A.png B.ppm")
    pw, ph, ppix, srgb, nidat = read_png(sys.argv[1])
    qw, qh, qpix = read_ppm(sys.argv[2])
    if (pw, ph) != (qw, qh):
        fail("size %dx%d vs PPM %dx%d" % (pw, ph, qw, qh))
    if not srgb:
        fail("no sRGB chunk")
    bad = sum(1 for i in range(0, len(ppix), 3) if ppix[i:i + 3] != qpix[i:i + 3])
    if bad:
        fail("%d of %d pixels differ from the PPM" % (bad, pw * ph))
    print("png_decode: ok %dx%d, %d IDAT chunks, pixels identical to the PPM" % (pw, ph, nidat))


if __name__ == "__main__":   # cli_chart.sh imports read_png
    main()
