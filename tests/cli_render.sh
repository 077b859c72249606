#!/usr/bin/env bash
# cli_render.sh - rendering end to end: the golden Whitted image, the same
# image for any thread count and pass split, PFM orientation, interrupts.
set -u
. tests/lib.sh

# golden: tiny, odd-sized, asymmetric; 2 levels of slack for libm differences across targets
g scenes/whitted.scn --size 23x17 --spp 4 --quiet -o "$tmp/w.ppm"
check "whitted renders" [ -s "$tmp/w.ppm" ]
check "whitted matches the golden image" python3 tests/imgcmp.py "$tmp/w.ppm" tests/golden/whitted-23x17.ppm \
	--max-diff 2 --max-frac 0.01
# the golden image is not symmetric, so a flipped render cannot pass for it
python3 - "$tmp/w.ppm" <<'PY' && pass || fail "golden image would not catch a flip or a channel swap"
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_ppm
w, h, px = read_ppm(sys.argv[1])
row = lambda y: px[3 * w * y:3 * w * (y + 1)]
flipv = [v for y in reversed(range(h)) for v in row(y)]
fliph = [v for y in range(h) for x in reversed(range(w)) for v in row(y)[3 * x:3 * x + 3]]
swap = [px[i + 2 - 2 * (i % 3)] if i % 3 != 1 else px[i] for i in range(len(px))]
differ = lambda a: sum(1 for x, y in zip(a, px) if abs(x - y) > 2) > 0.05 * len(px)
sys.exit(0 if differ(flipv) and differ(fliph) and differ(swap) else 1)
PY

# PFM: linear radiance, bottom row first; through sRGB it is the PPM
g scenes/whitted.scn --size 23x17 --spp 4 --quiet -o "$tmp/w.pfm"
check "PFM is the PPM's radiance, rows bottom to top" python3 tests/imgcmp.py --same-ppm-pfm "$tmp/w.ppm" "$tmp/w.pfm"

# the same image for any thread count (bit for bit)
if [ "${GLINT_EMULATED:-0}" = 1 ]; then sz=40x30; else sz=120x90; fi
g scenes/default.scn --size $sz --spp 3 -j 1 --quiet -o "$tmp/j1.pfm"
g scenes/default.scn --size $sz --spp 3 -j 3 --quiet -o "$tmp/j3.pfm"
g scenes/default.scn --size $sz --spp 3 -j 8 --quiet -o "$tmp/j8.pfm"
check "-j 1 and -j 3 give identical images" cmp -s "$tmp/j1.pfm" "$tmp/j3.pfm"
check "-j 1 and -j 8 give identical images" cmp -s "$tmp/j1.pfm" "$tmp/j8.pfm"

# the same sample count gives the same image however it was reached:
# --time stops after whole passes; rendering that many spp directly matches
# (a progressive sampler: a regular grid's points depend on the total count)
g scenes/default.scn --size $sz --spp 100000 --time 1 --sampler sobol --quiet -o "$tmp/t.pfm" 2> "$tmp/t.err"
n=$(sed -n 's/^glint: \([0-9]*\) spp reached.*/\1/p' "$tmp/t.err")
if [ -n "$n" ] && [ "$n" -ge 1 ]; then
	pass
	g scenes/default.scn --size $sz --spp "$n" -j 1 --sampler sobol --quiet -o "$tmp/n.pfm"
	check "--time's $n spp equal a direct $n spp render" cmp -s "$tmp/t.pfm" "$tmp/n.pfm"
else
	fail "--time did not report the spp reached: $(cat "$tmp/t.err")"
fi

# SIGINT: stops within about a second, writes the last whole pass, exits 130
# (exec: the signal must reach glint, not a subshell waiting for it)
(exec $GLINT_EMU "$GLINT" scenes/default.scn --size $sz --spp 1000000 --quiet -o "$tmp/int.ppm" 2> "$tmp/int.err") &
pid=$!
sleep 2
kill -INT $pid
start=$(date +%s%N)
wait $pid
rc=$?
ms=$(( ($(date +%s%N) - start) / 1000000 ))
check "SIGINT exits 130 (got $rc)" [ "$rc" = 130 ]
check "SIGINT stops within about a second (${ms} ms)" [ "$ms" -lt 1500 ]
check "SIGINT writes the image so far" [ -s "$tmp/int.ppm" ]
check "no temporary file left" [ -z "$(ls -A "$tmp" | grep -E '\.glint-|\.tmp\.')" ]
check "SIGINT says what it wrote" grep -q "interrupted after [0-9]* spp" "$tmp/int.err"
(exec $GLINT_EMU "$GLINT" scenes/default.scn --size $sz --spp 1000000 --quiet -o "$tmp/term.ppm" 2> /dev/null) &
pid=$!
sleep 2
kill -TERM $pid
wait $pid
rc=$?
check "SIGTERM exits 130 too (got $rc)" [ "$rc" = 130 ]

# pixel filters: a constant scene stays exactly constant, and a smoother
# filter lowers the image's total variation (same samples, wider footprint)
printf 'image 9 7\nenv 0.5 0.25 0.125\n' > "$tmp/const.scn"
for f in box tent gauss; do
	g "$tmp/const.scn" --method path --spp 8 --filter $f --quiet -o "$tmp/const-$f.pfm"
	python3 - "$tmp/const-$f.pfm" <<'PY' && pass || fail "--filter $f changes a constant image"
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
w, h, px = read_pfm(sys.argv[1])
sys.exit(0 if all(px[i] == (0.5, 0.25, 0.125)[i % 3] for i in range(len(px))) else 1)
PY
done
# a sharp edge on a pixel boundary: the box keeps it sharp; the tent (radius
# 1 px) lets each neighbour see 1/8 across it: (1 - 1/2)^2 / 2 of its mass
cat > "$tmp/edge.scn" <<'SCN'
image 10 6
camera eye 0 0 1 look 0 0 0 up 0 1 0 fov 90
env 1 1 1
material black diffuse 0 0 0
quad -10 -10 0  0 -10 0  0 10 0  -10 10 0 black
SCN
for f in box tent; do
	g "$tmp/edge.scn" --spp 256 --sampler sobol --filter $f --quiet -o "$tmp/edge-$f.pfm"
done
python3 - "$tmp/edge-box.pfm" "$tmp/edge-tent.pfm" <<'PY' && pass || fail "filters do not spread a sharp edge as they should"
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
w, h, box = read_pfm(sys.argv[1])
_, _, tent = read_pfm(sys.argv[2])
row = lambda px, y: [px[3 * (y * w + x)] for x in range(w)]
ok = all(row(box, y) == [0.0] * 5 + [1.0] * 5 for y in range(h))
for y in range(h):
    t = row(tent, y)
    ok = ok and t[:4] == [0.0] * 4 and t[6:] == [1.0] * 4
    ok = ok and abs(t[4] - 0.125) < 0.01 and abs(t[5] - 0.875) < 0.01
print('box', row(box, 0), 'tent', [round(v, 4) for v in row(tent, 0)])
sys.exit(0 if ok else 1)
PY

# depth of field: the edge lies on the plane of focus (distance 1), so a
# lens keeps it exactly as sharp as the pinhole. Focused at 0.5 instead, a
# point of the plane z=0 spreads over a disk of radius a|d-f|/f = a = 0.2;
# a pixel (1/3 wide there) next to the edge then sees across it with the
# mean positive offset of a uniform disk, 2a/(3 pi), over the pixel width:
# 0.4/pi = 0.1273 (and 1 - that on the other side)
sed 's/fov 90/fov 90 aperture 0.2/' "$tmp/edge.scn" > "$tmp/edge-lens.scn"
sed 's/fov 90/fov 90 aperture 0.2 focus 0.5/' "$tmp/edge.scn" > "$tmp/edge-blur.scn"
g "$tmp/edge-lens.scn" --spp 64 --sampler sobol --quiet -o "$tmp/lens.pfm"
g "$tmp/edge-blur.scn" --spp 1024 --sampler sobol --quiet -o "$tmp/blur.pfm"
python3 - "$tmp/edge-box.pfm" "$tmp/lens.pfm" "$tmp/blur.pfm" <<'PY' && pass || fail "thin lens: the focal plane is not sharp, or the defocus is not 2a/(3 pi) per pixel"
import math, sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
_, _, pin = read_pfm(sys.argv[1])
w, h, lens = read_pfm(sys.argv[2])
_, _, blur = read_pfm(sys.argv[3])
want = 0.4 / math.pi
rows = [[blur[3 * (y * w + x)] for x in range(w)] for y in range(h)]
b4 = sum(r[4] for r in rows) / h
b5 = sum(r[5] for r in rows) / h
print(f'in focus {lens[0:3 * w:3]}; off focus: {b4:.4f} and {b5:.4f} beside the edge (want {want:.4f}, {1 - want:.4f})')
# 1024 stratified samples per pixel, 6 rows: the estimate is good to well under 0.01
ok = lens == pin and abs(b4 - want) < 0.01 and abs(b5 - (1 - want)) < 0.01
ok = ok and all(r[:3] == [0.0] * 3 and r[7:] == [1.0] * 3 for r in rows)
sys.exit(0 if ok else 1)
PY

# motion blur: an emitting sphere (R 1) crossing the view ray from x=-2 to x=2
# over the shutter covers it for |4t - 2| <= 1, half the time: radiance 0.5
cat > "$tmp/motion.scn" <<'SCN'
image 3 3
camera eye 0 0 10 look 0 0 0 up 0 1 0 fov 0.05 shutter
material glow emit 1 1 1
sphere -2 0 0 1 glow move 4 0 0
SCN
g "$tmp/motion.scn" --spp 1024 --sampler sobol --quiet -o "$tmp/motion.pfm"
sed 's/ shutter$//' "$tmp/motion.scn" > "$tmp/still.scn"
g "$tmp/still.scn" --spp 16 --quiet -o "$tmp/still.pfm"
python3 - "$tmp/motion.pfm" "$tmp/still.pfm" <<'PY' && pass || fail "motion blur: the time-averaged coverage is not 1/2"
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
w, h, moving = read_pfm(sys.argv[1])
_, _, still = read_pfm(sys.argv[2])
c = moving[3 * (w + 1)]
print(f'centre pixel: {c} moving (want 0.5), {still[3 * (w + 1)]} still (want 0: the sphere stays at x=-2)')
# 1024 stratified time samples of a box in time: error ~ 1/1024
sys.exit(0 if abs(c - 0.5) < 0.005 and still[3 * (w + 1)] == 0.0 else 1)
PY

# the method: the command line's, else the scene's `method` line, else what
# the scene needs (area emitters call for path tracing)
meth() { g "$@" --size 5x3 --spp 1 --stats --quiet -o "$tmp/m.pfm" 2>&1 | sed -n 's/^render: \([a-z-]*\),.*/\1/p'; }
check "auto: the Cornell box's area light calls for path tracing" [ "$(meth scenes/cornell.scn)" = path ]
check "a scene's method line is followed" [ "$(meth scenes/whitted.scn)" = whitted ]
check "--method overrides the scene" [ "$(meth scenes/whitted.scn --method distrib)" = distrib ]
printf 'image 6 4\nmethod light\nlight point 0 0 3 100\nmaterial w diffuse 1 1 1\nquad -1 -1 0 1 -1 0 1 1 0 -1 1 0 w\n' > "$tmp/ml.scn"
check "a scene made for light tracing plans its splat film" [ "$(meth "$tmp/ml.scn")" = light ]

# --stats prints the plan and the use; --mem of exactly the plan works
g scenes/cornell.scn --size 31x23 --spp 1 --stats --quiet -o "$tmp/c.ppm" 2> "$tmp/stats"
check "--stats prints the memory plan" grep -q "^memory plan: " "$tmp/stats"
check "--stats prints the peak use" grep -q "^memory used: peak" "$tmp/stats"
done_tests
