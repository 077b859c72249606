#!/usr/bin/env python3
"""mkcpio.py OUT.gz NAME=PATH[:MODE]... - a gzipped newc initramfs (the
format the kernel unpacks, Documentation/driver-api/early-userspace), holding
regular files only; MODE in octal (default 644). No cpio tool needed."""
import gzip
import sys


def entry(name, data, mode, ino):
    name_b = name.encode() + b"\0"
    fields = [ino, mode, 0, 0, 1, 0, len(data), 0, 0, 0, 0, len(name_b), 0]
    head = b"070701" + b"".join(b"%08X" % f for f in fields)
    pad = lambda n: b"\0" * ((4 - n % 4) % 4)
    return head + name_b + pad(len(head) + len(name_b)) + data + pad(len(data))


out = bytearray()
for i, arg in enumerate(sys.argv[2:], start=1):
    name, path = arg.split("=", 1)
    mode = 0o644
    if ":" in path:
        path, m = path.rsplit(":", 1)
        mode = int(m, 8)
    out += entry(name, open(path, "rb").read(), 0o100000 | mode, i)
out += entry("TRAILER!!!", b"", 0, 0)
with gzip.open(sys.argv[1], "wb", compresslevel=6) as f:
    f.write(bytes(out))
