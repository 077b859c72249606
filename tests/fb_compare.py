#!/usr/bin/env python3
"""fb_compare.py FB PPM FORMAT W H STRIDE [YOFFSET] - check a framebuffer dump
against the PPM render of the same scene, pixel by pixel.

FORMAT: rgb565 bgr565 bgr24 (blue lowest byte) rgb24 xrgb8888 xbgr8888.
The expected screen is computed here from glint's documented rule
(platform/fb.h): image centred when it fits, else scaled to fit (aspect kept,
nearest sample at each screen pixel's centre) and centred; the rest black;
each 8-bit sRGB channel rounded to its bit length. YOFFSET: first line of the
visible buffer. Prints one line; exit 0 when every pixel matches."""
import sys

from imgcmp import read_ppm  # one PPM reader for every test script

FORMATS = {  # bytes per pixel, (offset, length) of r, g, b
    "rgb565": (2, (11, 5), (5, 6), (0, 5)),
    "bgr565": (2, (0, 5), (5, 6), (11, 5)),
    "bgr24": (3, (16, 8), (8, 8), (0, 8)),
    "rgb24": (3, (0, 8), (8, 8), (16, 8)),
    "xrgb8888": (4, (16, 8), (8, 8), (0, 8)),
    "xbgr8888": (4, (0, 8), (8, 8), (16, 8)),
}


def main():
    fb_path, ppm_path, fmt = sys.argv[1], sys.argv[2], sys.argv[3]
    xres, yres, stride = int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
    yoff = int(sys.argv[7]) if len(sys.argv) > 7 else 0
    bpp, chans = FORMATS[fmt][0], FORMATS[fmt][1:]
    iw, ih, pix = read_ppm(ppm_path)
    fb = open(fb_path, "rb").read()
    if len(fb) < (yoff + yres) * stride:
        print("fb_compare: %s is %d bytes, too short" % (fb_path, len(fb)))
        sys.exit(1)
    dw, dh = iw, ih
    if iw > xres or ih > yres:
        if iw * yres >= ih * xres:
            dw, dh = xres, max(1, ih * xres // iw)
        else:
            dw, dh = max(1, iw * yres // ih), yres
    ox, oy = (xres - dw) // 2, (yres - dh) // 2
    if sum(1 for i in range(0, len(pix), 3) if pix[i:i + 3] != b"\0\0\0") < len(pix) // 30:
        print("fb_compare: %s is (nearly) black: a useless reference" % ppm_path)
        sys.exit(1)
    bad = 0
    first = None
    for y in range(yres):
        for x in range(xres):
            dx, dy = x - ox, y - oy
            want = 0
            if 0 <= dx < dw and 0 <= dy < dh:
                sx = (2 * dx + 1) * iw // (2 * dw)
                sy = (2 * dy + 1) * ih // (2 * dh)
                rgb = pix[3 * (iw * sy + sx):3 * (iw * sy + sx) + 3]
                for c, (off, length) in zip(rgb, chans):
                    want |= round(c * ((1 << length) - 1) / 255) << off
            at = (yoff + y) * stride + x * bpp
            got = int.from_bytes(fb[at:at + bpp], "little")
            if got != want:
                bad += 1
                first = first or (x, y, got, want)
    if bad:
        print("fb_compare: %d of %d pixels differ; first at %r (got %#x want %#x)"
              % (bad, xres * yres, first[:2], first[2], first[3]))
        sys.exit(1)
    print("fb_compare: ok %s %dx%d stride %d, image %dx%d shown %dx%d at +%d+%d"
          % (fmt, xres, yres, stride, iw, ih, dw, dh, ox, oy))


if __name__ == "__main__":
    main()
