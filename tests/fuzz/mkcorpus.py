#!/usr/bin/env python3
"""mkcorpus.py - writes the seed corpora of tests/fuzz/corpus/TARGET and the
binary fixtures of tests/fuzz/fixtures (parts, PFMs, rays) from scenes/,
tests/data and fixed numbers. Run from the repository root; the output is
committed, so this is only rerun when the formats or the seeds change."""
import math, os, struct

SEP = b"\n#--8<--\n"   # fuzz.h FZ_SEP
ROOT = "tests/fuzz"


def put(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def pfm(w, h, px, trailer=None, scale=b"-1.0"):
    """px(x, y) -> (r, g, b), y down; PFM rows bottom to top."""
    out = b"PF\n%d %d\n%s\n" % (w, h, scale)
    for y in reversed(range(h)):
        for x in range(w):
            out += struct.pack("<3f", *px(x, y))
    if trailer:
        out += b"GLINTPART %d %d %d %d %d %d\n" % trailer
    return out


def part(x0, y0, x1, y1, W, H):
    return pfm(x1 - x0, y1 - y0, lambda x, y: (0.1 * (x + x0), 0.05 * (y + y0), 0.5), (x0, y0, x1, y1, W, H))


def rays(n, seed):
    """n rays at ball.obj (unit sphere): from a ring of eyes at distance 4
    to points near the centre, some short, some parallel to an axis."""
    out = b""
    for i in range(n):
        a = 2 * math.pi * (i * 0.618 + seed)
        o = (4 * math.cos(a), 0.5 * math.sin(3 * a), 4 * math.sin(a))
        t = (0.3 * math.sin(a * 5), 0.3 * math.cos(a * 7), 0.0)
        d = [t[k] - o[k] for k in range(3)]
        if i % 7 == 3:
            d = [-o[0], 0.0, 0.0]
        l = math.sqrt(sum(c * c for c in d)) or 1.0
        d = [c / l for c in d]
        tfar = 1e30 if i % 3 else 3.5
        out += struct.pack("<8f", *o, *d, 0.0, tfar)
    return out


# fixtures
fx = ROOT + "/fixtures/"
put(fx + "whole.pfm", pfm(4, 4, lambda x, y: (x * 0.25, y * 0.25, 1.0)))
put(fx + "part1.pfm", part(0, 0, 4, 2, 4, 4))
put(fx + "part2.pfm", part(0, 2, 4, 4, 4, 4))
put(fx + "ball.rays", rays(16, 0.0))

c = ROOT + "/corpus/"
# scene: the project's scenes (the small ones whole, default.scn cut), the
# test scenes, and scenes including in.obj / in.mtl
for name in sorted(os.listdir("scenes")):
    data = read("scenes/" + name)
    if len(data) > 4000:
        data = b"\n".join(data.split(b"\n")[:40]) + b"\n"
    put(c + "scene/" + name, data)
for name in sorted(os.listdir("tests/data")):
    if name.endswith(".scn"):
        put(c + "scene/data_" + name, read("tests/data/" + name))
mats_obj = read("tests/data/mats.obj").replace(b"mtllib mats.mtl", b"mtllib in.mtl")
mats_mtl = read("tests/data/mats.mtl")
put(c + "scene/inc_mats", b"image 8 6\nlight point 0 5 5 100\nmesh in.obj scale 2 rotate 0 1 0 30 translate 0 0 -1\n"
    + SEP + mats_obj + SEP + mats_mtl)
put(c + "scene/inc_override", b"material m glossy 0.2 0.3 0.4 0.5 0.5 0.5 roughness 0.3\n"
    b"material e emit 2 2 2 twosided\nmesh in.obj mat m\nmesh tri.obj mat e translate 0 2 0\n"
    b"camera eye 0 1 5 look 0 0 0 fov 45\n" + SEP + read("tests/data/poly.obj"))
put(c + "scene/inc_ball", b"method path\nenv 0.2 0.2 0.2\nmesh ball.obj\nmesh in.obj translate 0 -1 0\n"
    b"material m mirror 0.9 0.9 0.9\nsphere 0 0 0 0.3 m\n" + SEP + read("tests/data/forms.obj"))

# obj: the test OBJs, the ball, and OBJ + MTL pairs
for name in sorted(os.listdir("tests/data")):
    if name.endswith(".obj"):
        data = read("tests/data/" + name)
        if len(data) <= 4096:
            put(c + "obj/" + name, data)
put(c + "obj/ball.obj", read(fx + "ball.obj"))
put(c + "obj/mats_in", mats_obj + SEP + mats_mtl)
put(c + "obj/mats_bad", read("tests/data/bad_mtl.obj").replace(b"bad_mtl.mtl", b"in.mtl") + SEP
    + read("tests/data/bad_mtl.mtl"))
put(c + "obj/normals", b"mtllib in.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0.1 1\nvt 0 0\nvt 1 1\n"
    b"usemtl glow\nf 1/1/1 2/2/1 3/2/2 4/1/2\nf -1//1 -2//2 -3//1\ng grp\ns 1\no thing\n" + SEP
    + b"newmtl glow\nKe 1 1 1\nKd 0.5 0.5 0.5\nillum 2\nNs 10\n")

# pfm: plain, parts that merge, parts that do not, big-endian
whole = read(fx + "whole.pfm")
put(c + "pfm/plain", whole)
put(c + "pfm/plain_pair", whole + SEP + pfm(4, 4, lambda x, y: (0.5, 0.5, 0.5)))
put(c + "pfm/parts", read(fx + "part1.pfm") + SEP + read(fx + "part2.pfm"))
put(c + "pfm/part_alone", part(1, 1, 3, 2, 4, 3))
put(c + "pfm/overlap", part(0, 0, 4, 3, 4, 4) + SEP + part(0, 2, 4, 4, 4, 4))
put(c + "pfm/bigendian", pfm(2, 2, lambda x, y: (1, 2, 3), scale=b"1.0").replace(
    b"".join(struct.pack("<3f", 1, 2, 3) for _ in range(4)), b"".join(struct.pack(">3f", 1, 2, 3) for _ in range(4))))

# rays: byte 0 = mesh | kernel << 2 | occluded << 4 | layout << 5 (fuzz_rays.c)
for cfg in (0x02, 0x06, 0x0a, 0x0e, 0x12, 0x1e, 0x22, 0x46, 0x03):
    put(c + "rays/cfg%02x" % cfg, bytes([cfg]) + read(fx + "ball.rays")[:32 * (4 + cfg % 12)])
put(c + "rays/tri", bytes([0x00]) + struct.pack("<8f", 0.2, 0.2, 1, 0, 0, -1, 0, 1e30))

# cmdline: argument lists, one per line
cl = {
    "render": "tiny.scn\n-o\nout.ppm\n",
    "render_pfm": "tiny.scn\n--method\npath\n--sampler\nsobol\n-o\nout.pfm\n--stats\n",
    "render_png": "tiny.scn\n--method\nlight\n--size\n6x4\n-o\nx.png\n",
    "render_flags": "--method\ndistrib\n--filter\ngauss\n--adaptive\n0.1\n--seed\n7\n--bvh\ncompact\n"
                    "--bvh-quality\nmedium\n--light-select\nuniform\n--mem\n64M\n--time\n5\ntiny.scn\n",
    "tile": "tiny.scn\n--tile\n1/2\n-o\np.pfm\n",
    "region": "tiny.scn\n--region\n1,1,5,4\n-o\nr.pfm\n",
    "obj": "ball.obj\n--spp\n2\n--method\nwhitted\n",
    "help": "--help\n",
    "bad": "--size\n0x0\ntiny.scn\n",
    "bench": "bench\nball.obj\n--size\n4\n--modes\nsingle,packet\n--view\nv\n--camera\n0\n0\n5\n0\n0\n0\n40\n--light\n1\n2\n3\n",
    "bench_rays": "bench\nball.obj\n--rays\nball.rays\n--hits\nh.hits\n--occluded\n",
    "bench_save": "bench\ntri.obj\n--save-rays\ns.rays\n--bvh\nref\n",
    "merge": "merge\npart1.pfm\npart2.pfm\n-o\nm.png\n",
    "merge_one": "merge\nwhole.pfm\n-o\nm.ppm\n",
    "diff": "diff\nwhole.pfm\npart1.pfm\n",
}
for k, v in cl.items():
    put(c + "cmdline/" + k, v.encode())
