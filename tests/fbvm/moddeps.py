#!/usr/bin/env python3
"""moddeps.py MODDIR NAME [NAME=PARAMS]... - the kernel modules NAME needs,
in load order (dependencies first), one "path params" line each.

Reads each module's .modinfo ELF section ("depends=a,b"), so neither depmod
nor modinfo is needed. PARAMS (e.g. drm_kms_helper=drm_fbdev_overalloc=200)
are attached to the module of that name."""
import os
import struct
import sys


def modinfo(path):
    d = open(path, "rb").read()
    if d[:4] != b"\x7fELF" or d[4] != 2 or d[5] != 1:
        return {}
    shoff, = struct.unpack_from("<Q", d, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", d, 0x3A)
    secs = [struct.unpack_from("<IIQQQQIIQQ", d, shoff + i * shentsize) for i in range(shnum)]
    stroff = secs[shstrndx][4]
    info = {}
    for s in secs:
        name = d[stroff + s[0]:d.index(b"\0", stroff + s[0])]
        if name == b".modinfo":
            for kv in d[s[4]:s[4] + s[5]].split(b"\0"):
                if b"=" in kv:
                    k, v = kv.split(b"=", 1)
                    info.setdefault(k.decode(), v.decode())
    return info


moddir = sys.argv[1]
paths = {}
for dirpath, _, files in os.walk(moddir):
    for f in files:
        if f.endswith(".ko"):
            paths[f[:-3].replace("-", "_")] = os.path.join(dirpath, f)
params, wanted = {}, []
for arg in sys.argv[2:]:
    if "=" in arg:
        k, v = arg.split("=", 1)
        params[k] = v
    else:
        wanted.append(arg)
order, seen = [], set()


def visit(name):
    name = name.replace("-", "_")
    if name in seen:
        return
    seen.add(name)
    if name not in paths:
        sys.exit("moddeps.py: module %s not found (built in?)" % name)
    for dep in filter(None, modinfo(paths[name]).get("depends", "").split(",")):
        visit(dep)
    order.append(name)


for w in wanted:
    visit(w)
for name in order:
    print(paths[name], params.get(name, ""))
