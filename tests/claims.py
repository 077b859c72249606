#!/usr/bin/env python3
"""claims.py - region statistics for tests/cli_claims.sh (the failure scenes'
claims): relMSE of PFM images against a reference over the whole image or over
the pixels whose camera ray meets one of a scene's quads.

  claims.py relmse REF.pfm IMG.pfm [IMG.pfm ...]
      prints the relMSE of each image over the whole image
  claims.py plates SCENE.scn PREFIX REF.pfm IMG.pfm [IMG.pfm ...]
      per material whose name starts with PREFIX (p for Veach's plates p0..p3):
      over the pixels whose centre's camera ray hits a quad of it first and
      whose four neighbours do too (edges left out), the pixel count, then
      for each image relMSE:mean ratio to the reference, one line a material
  claims.py region MASK.pfm LO REF.pfm IMG.pfm [IMG.pfm ...]
      over the pixels where MASK's mean channel exceeds LO (a render of its
      own, so that choosing the pixels does not pick the reference's noise):
      the pixel count, then relMSE:mean ratio to the reference for each image

  claims.py stats REF.pfm IMG.pfm [IMG.pfm ...]
      over the whole image, for each image relMSE:mean ratio:fireflies:max
      err (glint chart's definitions: a firefly's luminance is above 10 x
      (the reference's brightest in its 3x3 neighbourhood + 0.01); max err is
      the largest per-pixel relMSE term)
  claims.py range IMG.pfm
      the mean, least and largest channel value and the non-finite count
  claims.py structure REF.pfm IMG.pfm [IMG.pfm ...]
      for each image relMSE:vertical correlation of its error, the error
      e = (x - r) of the first channel correlated with the pixel below it:
      sum e(x,y) e(x,y+1) / sum e(x,y)^2 over the rows that have one below.
      Near 1 when the error repeats down the columns (a sampler whose
      pattern is the same in every pixel, against vertical geometry), near
      0 for independent pixels, below 0 for blue noise.

relMSE is glint diff's: mean of (x - r)^2 / (r^2 + 0.01) over the channels.
The camera is glint's pinhole (src/cam.c): vertical fov, pixel centres."""
import math
import sys

from imgcmp import read_pfm

EPS = 1e-2


def relmse(img, ref, idx=None):
    idx = range(len(ref) // 3) if idx is None else idx
    s, n = 0.0, 0
    for i in idx:
        for c in range(3):
            r, x = ref[3 * i + c], img[3 * i + c]
            s += (x - r) ** 2 / (r * r + EPS)
            n += 1
    return s / max(n, 1)


def stats(img, ref, idx):
    mr = sum(sum(img[3 * i:3 * i + 3]) for i in idx) / max(1e-30, sum(sum(ref[3 * i:3 * i + 3]) for i in idx))
    return '%.6g:%.4f' % (relmse(img, ref, idx), mr)


def lum(p, i): return 0.2126 * p[3 * i] + 0.7152 * p[3 * i + 1] + 0.0722 * p[3 * i + 2]


def stability(img, ref, w, h):
    flies, top_err = 0, 0.0
    for y in range(h):
        for x in range(w):
            i = y * w + x
            top_err = max(top_err, relmse(img, ref, [i]))
            top = max(lum(ref, v * w + u) for v in range(max(0, y - 1), min(h, y + 2))
                      for u in range(max(0, x - 1), min(w, x + 2)))
            flies += lum(img, i) > 10 * (top + 0.01)
    return flies, top_err


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def tri_t(o, d, a, b, c):
    e1, e2 = sub(b, a), sub(c, a)
    p = cross(d, e2)
    det = dot(e1, p)
    if abs(det) < 1e-12:
        return None
    t0 = sub(o, a)
    u = dot(t0, p) / det
    q = cross(t0, e1)
    v = dot(d, q) / det
    t = dot(e2, q) / det
    return t if u >= 0 and v >= 0 and u + v <= 1 and t > 1e-6 else None


def parse_scene(path):
    cam, quads, spheres = None, [], []
    for line in open(path):
        w = line.split('#')[0].split()
        if not w:
            continue
        if w[0] == 'camera':
            k = {w[i]: i for i in range(len(w))}
            f = lambda name, n: [float(x) for x in w[k[name] + 1:k[name] + 1 + n]]
            up = f('up', 3) if 'up' in k else [0.0, 1.0, 0.0]
            cam = (f('eye', 3), f('look', 3), up, f('fov', 1)[0])
        elif w[0] == 'quad':
            v = [float(x) for x in w[1:13]]
            quads.append(([v[0:3], v[3:6], v[6:9], v[9:12]], w[13]))
        elif w[0] == 'sphere':
            spheres.append(([float(x) for x in w[1:4]], float(w[4])))
    return cam, quads, spheres


def first_hit(o, d, quads, spheres):
    best, name = math.inf, None
    for q, mat in quads:
        for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            t = tri_t(o, d, *tri)
            if t is not None and t < best:
                best, name = t, mat
    for c, r in spheres:
        oc = sub(o, c)
        b = dot(oc, d)
        disc = b * b - (dot(oc, oc) - r * r)
        if disc >= 0:
            t = -b - math.sqrt(disc)
            if t > 1e-6 and t < best:
                best, name = t, None
    return name


def plate_masks(scene, prefix, w, h):
    (eye, look, up, fov), quads, spheres = parse_scene(scene)
    fwd = norm(sub(look, eye))
    right = norm(cross(fwd, up))
    upv = cross(right, fwd)
    th, aspect = math.tan(0.5 * math.radians(fov)), w / h
    hit = []
    for y in range(h):
        for x in range(w):
            sx = (2 * (x + 0.5) / w - 1) * th * aspect
            sy = (1 - 2 * (y + 0.5) / h) * th
            d = norm([fwd[i] + sx * right[i] + sy * upv[i] for i in range(3)])
            hit.append(first_hit(eye, d, quads, spheres))
    masks = {}
    for y in range(1, h - 1):
        for x in range(1, w - 1):
            m = hit[y * w + x]
            if m and m.startswith(prefix) and all(hit[(y + dy) * w + x + dx] == m
                                               for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))):
                masks.setdefault(m, []).append(y * w + x)
    return masks


def main(argv):
    if argv[1] == 'relmse':
        _, _, ref = read_pfm(argv[2])
        print(' '.join('%.6g' % relmse(read_pfm(p)[2], ref) for p in argv[3:]))
    elif argv[1] == 'plates':
        w, h, ref = read_pfm(argv[4])
        imgs = [read_pfm(p)[2] for p in argv[5:]]
        for name, idx in sorted(plate_masks(argv[2], argv[3], w, h).items()):
            print(name, len(idx), ' '.join(stats(im, ref, idx) for im in imgs))
    elif argv[1] == 'region':
        w, h, mask = read_pfm(argv[2])
        lo = float(argv[3])
        ref = read_pfm(argv[4])[2]
        idx = [i for i in range(w * h) if sum(mask[3 * i:3 * i + 3]) / 3 > lo]
        print(len(idx), ' '.join(stats(read_pfm(p)[2], ref, idx) for p in argv[5:]))
    elif argv[1] == 'stats':
        w, h, ref = read_pfm(argv[2])
        out = []
        for p in argv[3:]:
            img = read_pfm(p)[2]
            flies, top = stability(img, ref, w, h)
            out.append('%s:%d:%.6g' % (stats(img, ref, range(w * h)), flies, top))
        print(' '.join(out))
    elif argv[1] == 'structure':
        w, h, ref = read_pfm(argv[2])
        out = []
        for p in argv[3:]:
            img = read_pfm(p)[2]
            e = [img[3 * i] - ref[3 * i] for i in range(w * h)]
            num = sum(e[i] * e[i + w] for i in range(w * (h - 1)))
            den = sum(e[i] * e[i] for i in range(w * (h - 1)))
            out.append('%.6g:%.4f' % (relmse(img, ref), num / den if den > 0 else 0.0))
        print(' '.join(out))
    elif argv[1] == 'range':
        img = read_pfm(argv[2])[2]
        fin = [v for v in img if math.isfinite(v)]
        print('%.6g %.6g %.6g %d' % (sum(fin) / max(1, len(fin)), min(fin), max(fin), len(img) - len(fin)))
    else:
        sys.exit('usage: see the header')


if __name__ == '__main__':
    main(sys.argv)
