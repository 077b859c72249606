#!/usr/bin/env bash
# rooms.sh IN.obj OUT.obj [N] - a large interior for the benchmark, written
# at bench time (never committed: the mesh is a third party's): N copies of
# IN (default 5) in a row along x, each offset by the mesh's x extent, the
# middle copy in place, so that BENCH.md's interior view of sponza
# (--camera -9 2.5 0 9 4 0 60 --light 0 12 0) stands inside the middle
# room of a 5x1 row (5 x 66,454 = 332,270 triangles from sponza.obj). Only
# v and f lines are kept (f with vertex indices only): glint bench traces
# positions. Primitive k of copy c is triangle k of IN plus c times IN's
# triangle count, as BENCH.md numbers them (fan triangulation, file order).
set -eu
in=${1:?usage: rooms.sh IN.obj OUT.obj [N]}
out=${2:?usage: rooms.sh IN.obj OUT.obj [N]}
n=${3:-5}
tmp="$out.tmp.$$"
awk -v n="$n" '
# pass 1: vertex count and x extent
FNR == NR { if ($1 == "v") { nv++; x = $2 + 0; if (nv == 1 || x < lo) lo = x; if (nv == 1 || x > hi) hi = x } next }
FNR == 1 { if (nv == 0) { print "rooms.sh: " FILENAME ": no vertices" > "/dev/stderr"; exit 2 }
	   w = hi - lo; c = int(n / 2)
	   printf "# %d copies of %s in a row along x, %.6f apart (tests/rooms.sh)\n", n, FILENAME, w }
{ line[++nl] = $0 }
END {
	if (nv == 0) exit 2
	for (k = 0; k < n; k++) {
		dx = (k - c) * w; base = k * nv
		for (i = 1; i <= nl; i++) {
			m = split(line[i], f, " ")
			if (f[1] == "v") printf "v %.9g %s %s\n", f[2] + dx, f[3], f[4]
			else if (f[1] == "f") {
				s = "f"
				for (j = 2; j <= m; j++) {
					split(f[j], ix, "/"); v = ix[1] + 0
					if (v < 0) { print "rooms.sh: relative indices are not handled" > "/dev/stderr"; exit 2 }
					s = s " " (v + base)
				}
				print s
			}
		}
	}
}' "$in" "$in" > "$tmp"
mv "$tmp" "$out"
