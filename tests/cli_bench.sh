#!/usr/bin/env bash
# cli_bench.sh - `glint bench`: well-formed lines, BENCH.md's primary rays
# recomputed independently (python, double precision), the --rays/--hits
# round trip against a brute-force trace, and one-line exit-2 errors.
set -u
. tests/lib.sh

teapot=${GLINT_SHARED:-../shared}/meshes/teapot.obj
have_py=0
command -v python3 > /dev/null && have_py=1
size=24
[ "${GLINT_EMULATED:-0}" = 1 ] && size=12

# --- a run on the teapot: the line shapes and the cross-mode agreement ---
if [ -f "$teapot" ]; then
	$GLINT_EMU "$GLINT" bench "$teapot" --size $size --reps 1 --threads 2 --save-rays "$tmp/prim.rays" \
		> "$tmp/out" 2> "$tmp/err"
	rc=$?
	check "bench teapot: exit 0 (got $rc: $(head -c 300 "$tmp/err"))" [ "$rc" = 0 ]
	check "bench teapot: nothing on stderr" [ ! -s "$tmp/err" ]
	num='[0-9]+(\.[0-9]+)?'
	bad=$(grep -vcE "^(BVH mesh=teapot\.obj layout=(fast|compact) quality=(high|medium) build_threads=1 build_ms=$num nodes=[0-9]+ bytes=[0-9]+ bytes_per_tri=$num refs_per_tri=$num|CHECK mesh=teapot\.obj view=default set=(primary|bounce|shadow)( mode=(single|packet|stream|block))?( threads=all)? rays=[0-9]+( hits=[0-9]+ sum_t=$num| occluded=[0-9]+)?( differ=[0-9]+)?|RESULT mesh=teapot\.obj view=default test=(primary|bounce|shadow)_(single|packet|stream|block) threads=[12] rays=[0-9]+ mrays=$num)\$" "$tmp/out")
	check "bench teapot: every line well-formed ($bad are not)" [ "$bad" = 0 ]
	check "bench teapot: 4 BVH lines (2 layouts x 2 qualities)" [ "$(grep -c '^BVH' "$tmp/out")" = 4 ]
	check "bench teapot: 24 RESULT lines (3 sets x 4 modes x 1, 2 threads)" [ "$(grep -c '^RESULT' "$tmp/out")" = 24 ]
	check "bench teapot: every mode and thread count finds the same primitives" \
		[ -z "$(grep -E 'differ=[1-9]' "$tmp/out")" ]
	prim_hits=$(sed -n 's/^CHECK .*set=primary rays=[0-9]* hits=\([0-9]*\) .*/\1/p' "$tmp/out")
	bounce_rays=$(sed -n 's/^CHECK .*set=bounce rays=\([0-9]*\) hits=.*/\1/p' "$tmp/out")
	check "bench teapot: some primary rays hit ($prim_hits)" [ "${prim_hits:-0}" -gt 0 ]
	check "bench teapot: one bounce ray per primary hit ($bounce_rays vs $prim_hits)" [ "$bounce_rays" = "$prim_hits" ]
	check "bench teapot: --save-rays wrote size^2 records" [ "$(wc -c < "$tmp/prim.rays")" = $((32 * size * size)) ]

	# the saved primary set traced through --rays gives bench's CHECK line
	$GLINT_EMU "$GLINT" bench "$teapot" --rays "$tmp/prim.rays" --hits "$tmp/prim.hits" --threads 2 > "$tmp/out2" 2>&1
	rc=$?
	check "bench --rays primary: exit 0 (got $rc: $(head -c 300 "$tmp/out2"))" [ "$rc" = 0 ]
	if [ $have_py = 1 ]; then
		python3 - "$tmp/prim.hits" "$tmp/out" <<'EOF' > "$tmp/py" 2>&1
import struct, sys, re
data = open(sys.argv[1], 'rb').read()
hits, s = 0, 0.0
for i in range(0, len(data), 8):
    t, p = struct.unpack('<fI', data[i:i + 8])
    if p != 0xFFFFFFFF:
        hits += 1
        s += t
line = [l for l in open(sys.argv[2]) if l.startswith('CHECK') and 'set=primary rays' in l][0]
h = int(re.search(r'hits=(\d+)', line).group(1)); st = float(re.search(r'sum_t=([0-9.]+)', line).group(1))
print('ok' if h == hits and abs(s - st) <= 1e-4 * max(1.0, st) else 'bad %d %.6f vs %s' % (hits, s, line.strip()))
EOF
		check "bench --rays on the saved primary set agrees with bench's CHECK line: $(cat "$tmp/py")" [ "$(cat "$tmp/py")" = ok ]

		# BENCH.md's primary rays, independently in double precision
		python3 - "$teapot" "$tmp/prim.rays" $size <<'EOF' > "$tmp/py" 2>&1
import math, struct, sys
path, rays, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
lo = [math.inf] * 3; hi = [-math.inf] * 3
for l in open(path):
    if l.startswith('v '):
        v = [struct.unpack('f', struct.pack('f', float(x)))[0] for x in l.split()[1:4]]
        lo = [min(a, b) for a, b in zip(lo, v)]; hi = [max(a, b) for a, b in zip(hi, v)]
c = [(a + b) / 2 for a, b in zip(lo, hi)]
r = math.sqrt(sum((b - a) ** 2 for a, b in zip(lo, hi))) / 2
e = [math.sin(math.pi / 4) * math.cos(math.pi / 6), math.sin(math.pi / 6), math.cos(math.pi / 4) * math.cos(math.pi / 6)]
eye = [ci + ei * r / math.sin(math.radians(20)) for ci, ei in zip(c, e)]
fwd = [-x for x in e]
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a):
    l = math.sqrt(sum(x * x for x in a)); return [x / l for x in a]
right = norm(cross(fwd, [0, 1, 0])); up = cross(right, fwd)
th = math.tan(math.radians(20))
data = open(rays, 'rb').read()
def f32(x): return struct.unpack('f', struct.pack('f', x))[0]
def ulps(a, b):
    ia = struct.unpack('<i', struct.pack('<f', a))[0]; ib = struct.unpack('<i', struct.pack('<f', b))[0]
    return abs(ia - ib)
worst = 0
for y in range(n):
    for x in range(n):
        sx = (2 * (x + 0.5) / n - 1) * th; sy = (1 - 2 * (y + 0.5) / n) * th
        d = norm([f + sx * rr + sy * u for f, rr, u in zip(fwd, right, up)])
        want = [f32(v) for v in eye + d + [0.0, 1e30]]
        got = struct.unpack('<8f', data[32 * (y * n + x):32 * (y * n + x) + 32])
        worst = max(worst, max(ulps(a, b) for a, b in zip(got, want)))
print('ok' if worst <= 1 else 'worst %d ulps' % worst)
EOF
		check "bench primary rays = BENCH.md's definition recomputed in python (<= 1 ulp): $(cat "$tmp/py")" [ "$(cat "$tmp/py")" = ok ]
	else
		skip "python3 not found: primary-ray and hit-file cross-checks"
	fi
else
	skip "shared teapot.obj not found: bench run"
fi

# --- --rays / --hits against a brute-force trace on a small mesh ---
if [ $have_py = 1 ]; then
	python3 - "$tmp" <<'EOF'
import random, struct, sys
d = sys.argv[1]
rnd = random.Random(7)
with open(d + '/small.obj', 'w') as f:
    nv = 0
    for k in range(40):
        cx, cy, cz = (rnd.uniform(-1, 1) for _ in range(3))
        for j in range(3):
            f.write('v %.6f %.6f %.6f\n' % (cx + rnd.uniform(-0.4, 0.4), cy + rnd.uniform(-0.4, 0.4), cz + rnd.uniform(-0.4, 0.4)))
        f.write('f %d %d %d\n' % (nv + 1, nv + 2, nv + 3)); nv += 3
    # a quad: fan-triangulated into two primitives, ids 40 and 41
    f.write('v -1.5 -1.5 1.5\nv 1.5 -1.5 1.5\nv 1.5 1.5 1.6\nv -1.5 1.5 1.7\n')
    f.write('f %d %d %d %d\n' % (nv + 1, nv + 2, nv + 3, nv + 4))
with open(d + '/small.rays', 'wb') as f:
    for i in range(600):
        o = [rnd.uniform(-2.5, 2.5) for _ in range(3)]
        t = [rnd.uniform(-1, 1) for _ in range(3)]
        dv = [b - a for a, b in zip(o, t)]
        tfar = 1e30 if i % 3 else rnd.uniform(0.2, 2.0)
        tnear = 0.0 if i % 5 else rnd.uniform(0.0, 0.3)
        f.write(struct.pack('<8f', *o, *dv, tnear, tfar))
EOF
	for q in closest occluded; do
		flag=""; [ $q = occluded ] && flag=--occluded
		$GLINT_EMU "$GLINT" bench "$tmp/small.obj" --rays "$tmp/small.rays" --hits "$tmp/small.$q.hits" $flag \
			> "$tmp/out" 2> "$tmp/err"
		check "bench --rays ($q): exit 0 ($(head -c 200 "$tmp/err"))" [ $? = 0 ]
		check "bench --rays ($q): 8 bytes per ray" [ "$(wc -c < "$tmp/small.$q.hits" 2>/dev/null)" = $((600 * 8)) ]
		check "bench --rays ($q): no temporary left" [ -z "$(ls -A "$tmp" | grep -E '\.glint-|\.tmp\.')" ]
		python3 - "$tmp" $q <<'EOF' > "$tmp/py" 2>&1
import struct, sys
d, q = sys.argv[1], sys.argv[2]
V, T = [], []
for l in open(d + '/small.obj'):
    w = l.split()
    if not w: continue
    if w[0] == 'v': V.append([struct.unpack('f', struct.pack('f', float(x)))[0] for x in w[1:4]])
    if w[0] == 'f':
        ix = [int(x) - 1 for x in w[1:]]
        for k in range(1, len(ix) - 1): T.append((ix[0], ix[k], ix[k + 1]))
def sub(a, b): return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
rays = open(d + '/small.rays', 'rb').read(); hits = open(d + '/small.%s.hits' % q, 'rb').read()
bad = amb = nhit = 0
for i in range(len(rays) // 32):
    r = struct.unpack('<8f', rays[32 * i:32 * i + 32]); o, dv, tn, tf = r[0:3], r[3:6], r[6], r[7]
    found = []   # (t, prim, margin): margin = distance of u, v, t from the test's edges
    for k, (a, b, c) in enumerate(T):
        p0 = V[a]; e1 = sub(V[b], p0); e2 = sub(V[c], p0)
        pv = cross(dv, e2); det = dot(e1, pv)
        if det == 0: continue
        tv = sub(o, p0); u = dot(tv, pv) / det; qv = cross(tv, e1); v = dot(dv, qv) / det; t = dot(e2, qv) / det
        m = min(abs(u), abs(v), abs(1 - u - v), abs(t - tn) / max(1, t), abs(tf - t) / max(1, t))
        if u >= 0 and v >= 0 and u + v <= 1 and tn <= t <= tf: found.append((t, k, m))
        elif m < 1e-5: found.append((None, k, m))   # a near miss: ambiguous in float
    found.sort(key=lambda x: (x[0] is None, x[0] if x[0] is not None else 0))
    t_got, p_got = struct.unpack('<fI', hits[8 * i:8 * i + 8])
    real = [f for f in found if f[0] is not None]
    if any(f[2] < 1e-5 for f in found) or (len(real) > 1 and real[1][0] - real[0][0] < 1e-5 * max(1, real[0][0])):
        amb += 1; continue
    if q == 'occluded':
        ok = p_got == 0xFFFFFFFF and t_got == (1.0 if real else 0.0)
    elif real:
        nhit += 1
        ok = p_got == real[0][1] and abs(t_got - real[0][0]) <= 1e-5 * max(1, real[0][0])
    else:
        ok = p_got == 0xFFFFFFFF and t_got == float('inf')
    bad += not ok
print('ok' if bad == 0 and amb < 30 and (q == 'occluded' or nhit > 100) else 'bad=%d ambiguous=%d hits=%d' % (bad, amb, nhit))
EOF
		check "bench --rays ($q) agrees with a brute-force trace in python: $(cat "$tmp/py")" [ "$(cat "$tmp/py")" = ok ]
	done
else
	skip "python3 not found: --rays/--hits round trip"
fi

# --- bad input: one line, exit 2 ---
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$tmp/tri.obj"
head -c 100 /dev/zero > "$tmp/odd.rays"

# --- the camera as glint renders it: --eye, --look, --up, --fov over the default view ---
# b NAME ARGS...: the primary set of an 8x8 bench on the triangle in $tmp/NAME.rays
b() { local n=$1; shift; $GLINT_EMU "$GLINT" bench "$tmp/tri.obj" --size 8 --reps 1 -j 1 --modes single \
	--save-rays "$tmp/$n.rays" "$@" > "$tmp/$n.out" 2>&1; echo $? > "$tmp/$n.rc"; }
b cam --camera 0.1 0.2 3 0.3 0.3 0 35
b eye --eye 0.1,0.2,3 --look 0.3,0.3,0 --fov 35
check "bench --eye/--look/--fov: exit 0 ($(head -c 200 "$tmp/eye.out"))" [ "$(cat "$tmp/eye.rc")" = 0 ]
check "bench --eye/--look/--fov are --camera: the same primary rays" cmp -s "$tmp/cam.rays" "$tmp/eye.rays"
check "bench --eye/--look/--fov are --camera: the same CHECK lines, view=custom" \
	eval '[ -n "$(grep "^CHECK.*view=custom" "$tmp/eye.out")" ] && [ "$(grep ^CHECK "$tmp/cam.out")" = "$(grep ^CHECK "$tmp/eye.out")" ]'
b up --camera 0.1 0.2 3 0.3 0.3 0 35 --up 0,2,0
check "bench --up 0,2,0 is the default up (+Y, any length)" cmp -s "$tmp/cam.rays" "$tmp/up.rays"
b light --eye 0.1,0.2,3 --light 1,1,1
check "bench --light with --eye: exit 0 ($(head -c 200 "$tmp/light.out"))" [ "$(cat "$tmp/light.rc")" = 0 ]
if [ $have_py = 1 ]; then
	b def
	b down --up 0,-1,0
	b eyeonly --eye 0.25,0.25,4
	b fov --fov 20
	$PY - "$tmp" > "$tmp/py" 2>&1 <<'PY'
import math, struct, sys
t = sys.argv[1]
def rays(n):
    b = open('%s/%s.rays' % (t, n), 'rb').read()
    return [struct.unpack_from('<8f', b, 32 * i) for i in range(len(b) // 32)]
def unit(v):
    l = math.sqrt(sum(x * x for x in v)); return [x / l for x in v]
d, down, eo, fov = rays('def'), rays('down'), rays('eyeonly'), rays('fov')
W = 8
bad = []
# --up 0,-1,0 turns the image half a turn: pixel (x, y) looks where (7-x, 7-y) did
for i in range(64):
    x, y = i % W, i // W
    j = (W - 1 - y) * W + (W - 1 - x)
    if max(abs(a - b) for a, b in zip(down[i][3:6], d[j][3:6])) > 1e-6 or down[i][:3] != d[j][:3]:
        bad.append('up -Y pixel %d' % i)
# --eye alone keeps the default look-at point (the box centre 0.5,0.5,0): the four centre pixels look at it
eye = (0.25, 0.25, 4.0)
fwd = unit([0.5 - eye[0], 0.5 - eye[1], 0.0 - eye[2]])
mid = unit([sum(eo[(3 + a) * W + 3 + b][3 + k] for a in (0, 1) for b in (0, 1)) for k in range(3)])
if any(abs(r[k] - eye[k]) > 1e-6 for r in eo for k in range(3)) or max(abs(a - b) for a, b in zip(mid, fwd)) > 1e-5:
    bad.append('--eye alone')
# --fov alone keeps the default eye and axis; the corner ray's slope is tan(fov/2) of it
axis = unit([sum(d[(3 + a) * W + 3 + b][3 + k] for a in (0, 1) for b in (0, 1)) for k in range(3)])
def slope(r):
    c = sum(r[3 + k] * axis[k] for k in range(3)); return math.sqrt(max(0.0, 1 - c * c)) / c
ratio = slope(fov[0]) / slope(d[0])
if fov[0][:3] != d[0][:3] or abs(ratio - math.tan(math.radians(10)) / math.tan(math.radians(20))) > 1e-3:
    bad.append('--fov alone (ratio %.6f)' % ratio)
print('ok' if not bad else ' '.join(bad))
PY
	check "bench --up/--eye/--fov each over the default view: $(cat "$tmp/py")" [ "$(cat "$tmp/py")" = ok ]
else
	skip "python3 not found: bench --up/--eye/--fov ray checks"
fi
expect_fail() {   # NAME PATTERN ARGS...
	local name=$1 pat=$2; shift 2
	$GLINT_EMU "$GLINT" bench "$@" > "$tmp/stdout" 2> "$tmp/stderr"
	local rc=$?
	check "$name: exit 2 (got $rc)" [ "$rc" = 2 ]
	check "$name: one line on stderr ($(head -c 200 "$tmp/stderr"))" [ "$(wc -l < "$tmp/stderr")" = 1 ]
	check "$name: nothing on stdout" [ ! -s "$tmp/stdout" ]
	if grep -qE -- "$pat" "$tmp/stderr"; then pass; else fail "$name: '$(cat "$tmp/stderr")' does not match '$pat'"; fi
}
expect_fail "no mesh" "no mesh given"
expect_fail "unknown flag" "unknown option: --frob" "$tmp/tri.obj" --frob
expect_fail "bad --size" "--size" "$tmp/tri.obj" --size 0
expect_fail "bad --bvh" "--bvh" "$tmp/tri.obj" --bvh bogus
expect_fail "bad --modes" "--modes" "$tmp/tri.obj" --modes single,warp
expect_fail "bad --threads" "--threads" "$tmp/tri.obj" --threads many
expect_fail "short --camera" "--camera wants 7 numbers" "$tmp/tri.obj" --camera 1 2 3
expect_fail "bad --camera number" "not a number: x" "$tmp/tri.obj" --camera 1 2 3 4 5 x 60
expect_fail "bad --eye" "--eye wants 3 values" "$tmp/tri.obj" --eye 1,2
expect_fail "bad --fov" "--fov wants degrees in \(0, 180\), got: 0" "$tmp/tri.obj" --fov 0
expect_fail "--up along the view" "degenerate view .*along --up" "$tmp/tri.obj" --size 4 --camera 0 0 3 0 0 0 40 --up 0,0,1
expect_fail "missing mesh file" "nosuch\.obj" "$tmp/nosuch.obj" --size 4
expect_fail "--rays without --hits" "--rays and --hits" "$tmp/tri.obj" --rays "$tmp/odd.rays"
expect_fail "ray file not whole records" "odd\.rays: 100 bytes" "$tmp/tri.obj" --rays "$tmp/odd.rays" --hits "$tmp/o.hits"
expect_fail "missing ray file" "none\.rays" "$tmp/tri.obj" --rays "$tmp/none.rays" --hits "$tmp/o.hits"
check "no hits file after a failure" [ ! -e "$tmp/o.hits" ]
done_tests
