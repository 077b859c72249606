#!/usr/bin/env python3
"""imgcmp.py - compare two images (PPM P6 or PFM) for the CLI tests.

  imgcmp.py A B [--max-diff N] [--max-frac F]   exit 0 when every channel
      differs by at most N (8-bit levels, or absolute for PFM) except for a
      fraction F of the channels; prints the worst difference.
  imgcmp.py --same-ppm-pfm A.ppm B.pfm          the PFM, through sRGB, gives
      the PPM's bytes (checks PFM row order and channel order)
"""
import struct
import sys


def read_ppm(path):
    """(w, h, pixel bytes) of an 8-bit P6 PPM; '#' comments in the header allowed."""
    data = open(path, 'rb').read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            while data[pos:pos + 1] not in (b'\n', b''):
                pos += 1
            continue
        start = pos
        while data[pos:pos + 1] and not data[pos:pos + 1].isspace():
            pos += 1
        if start == pos:
            raise SystemExit(f'{path}: truncated PPM header')
        fields.append(data[start:pos])
    pos += 1
    if fields[0] != b'P6' or fields[3] != b'255':
        raise SystemExit(f'{path}: not an 8-bit P6 PPM')
    w, h = int(fields[1]), int(fields[2])
    px = data[pos:pos + 3 * w * h]
    if len(px) != 3 * w * h:
        raise SystemExit(f'{path}: truncated PPM')
    return w, h, px


def read_pfm(path):
    data = open(path, 'rb').read()
    tag, rest = data.split(b'\n', 1)
    dims, rest = rest.split(b'\n', 1)
    scale, rest = rest.split(b'\n', 1)
    if tag != b'PF':
        raise SystemExit(f'{path}: not a colour PFM')
    w, h = map(int, dims.split())
    endian = '<' if float(scale) < 0 else '>'
    vals = struct.unpack(endian + f'{3 * w * h}f', rest[:12 * w * h])
    rows = [vals[3 * w * y:3 * w * (y + 1)] for y in range(h)]
    rows.reverse()  # PFM stores the bottom row first
    return w, h, [v for row in rows for v in row]


def read(path):
    return read_pfm(path) if path.lower().endswith('.pfm') else read_ppm(path)


def srgb8(v):
    if not v > 0:
        return 0
    if v >= 1:
        return 255
    s = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return int(s * 255 + 0.5)


def main(argv):
    if argv[0] == '--same-ppm-pfm':
        w1, h1, a = read_ppm(argv[1])
        w2, h2, b = read_pfm(argv[2])
        if (w1, h1) != (w2, h2):
            print(f'sizes differ: {w1}x{h1} vs {w2}x{h2}')
            return 1
        bad = sum(1 for x, y in zip(a, b) if abs(x - srgb8(y)) > 1)
        print(f'{bad} of {len(a)} channels differ by more than 1 level')
        return 1 if bad else 0
    max_diff, max_frac = 0.0, 0.0
    if '--max-diff' in argv:
        max_diff = float(argv[argv.index('--max-diff') + 1])
    if '--max-frac' in argv:
        max_frac = float(argv[argv.index('--max-frac') + 1])
    w1, h1, a = read(argv[0])
    w2, h2, b = read(argv[1])
    if (w1, h1) != (w2, h2):
        print(f'sizes differ: {w1}x{h1} vs {w2}x{h2}')
        return 1
    diffs = [abs(x - y) for x, y in zip(a, b)]
    worst = max(diffs) if diffs else 0
    over = sum(1 for d in diffs if d > max_diff)
    print(f'worst difference {worst}, {over} of {len(diffs)} channels over {max_diff}')
    return 0 if over <= max_frac * len(diffs) else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
