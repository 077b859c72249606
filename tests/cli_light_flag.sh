#!/usr/bin/env bash
# cli_light_flag.sh - --light point X,Y,Z,WATTS and --light sky R,G,B light
# any scene or OBJ as a `light point` line or a uniform env would:
#   1. a point light of W watts at height d above a diffuse plane of albedo
#      rho gives the analytic irradiance E = W / (4 pi d^2) below it and the
#      radiance rho E / pi, in a .scn that has no light of its own (which
#      without the flag is refused as black) and in a bare OBJ (whose
#      automatic light the flag replaces);
#   2. a sky of radiance L over that plane gives the furnace value rho L on
#      the plane and L beside it, added to the scene's own env;
#   3. the flag given twice adds two lights: the image is the sum of the two
#      images with one light each;
#   4. a malformed value is one line "glint: --light: ..." and exit 2, with
#      nothing written.
set -u
. tests/lib.sh
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=4x4 spp=4; else size=12x12 spp=16; fi

# render NAME ARGS...: renders to $tmp/NAME.pfm, checks exit 0 and no stderr
render() {
	local name=$1; shift
	g "$@" --size "$size" --quiet -o "$tmp/$name.pfm" > "$tmp/stdout" 2> "$tmp/stderr"
	local rc=$?
	if [ "$rc" = 0 ] && [ ! -s "$tmp/stderr" ]; then pass; else fail "$name: exit $rc $(head -c 300 "$tmp/stderr")"; fi
}

# mean_near NAME WANT REL: the mean of every channel of every pixel is WANT,
# within REL (relative: what the geometry leaves, e.g. the cos^3 falloff over
# the field of view) plus four standard errors of the mean over the pixels
# (what the sample count leaves); the channels must be grey and finite
mean_near() {
	local out
	out=$($PY - "$tmp/$1.pfm" "$2" "$3" <<'PY'
import math, sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
path, want, rel = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
try:
    w, h, px = read_pfm(path)
except (OSError, SystemExit) as e:
    print(f'no image ({e})'); sys.exit()
if not all(math.isfinite(v) for v in px):
    print('a channel is not finite'); sys.exit()
n = w * h
grey = [px[3 * i] for i in range(n)]
if any(abs(px[3 * i + c] - grey[i]) > 1e-6 * max(1.0, grey[i]) for i in range(n) for c in (1, 2)):
    print('not grey'); sys.exit()
mean = sum(grey) / n
sd = math.sqrt(sum((v - mean) ** 2 for v in grey) / max(1, n - 1))
tol = rel * want + 4 * sd / math.sqrt(n)
print('OK' if abs(mean - want) <= tol else f'mean {mean:.6g}, want {want:.6g} +- {tol:.3g} (sd {sd:.3g} over {n} pixels)')
PY
)
	if [ "$out" = OK ]; then pass; else fail "$1: $out"; fi
}

# point_near NAME FOV: the image of the plane below the point light (rho, W,
# d as set below), seen from the light through a square FOV degree view, is
# pixel by pixel L = rho W / (4 pi^2 d^2 (1 + u^2 + v^2)^(3/2)) over the
# pixel's square (u, v) of the image plane at distance 1 (E = W cos / (4 pi
# r^2) with r = d sqrt(1 + u^2 + v^2) and cos = d / r, times rho / pi),
# averaged over 16 x 16 points of each pixel. The mean over the image must
# match within 0.1 % (the quadrature) plus four standard errors of the
# pixels' difference from their own expected value (the sample count).
point_near() {
	local out
	out=$($PY - "$tmp/$1.pfm" "$2" "$rho" "$W" "$d" <<'PY'
import math, sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
path, fov, rho, watts, d = sys.argv[1], *map(float, sys.argv[2:])
try:
    w, h, px = read_pfm(path)
except (OSError, SystemExit) as e:
    print(f'no image ({e})'); sys.exit()
t, k = math.tan(math.radians(fov / 2)), 16
def pixel(i, n):   # the k sub-points of pixel i of n along one axis, in [-t, t]
    return [t * (2 * (i + (a + 0.5) / k) / n - 1) for a in range(k)]
c = rho * watts / (4 * math.pi ** 2 * d * d)
want = [sum(c * (1 + u * u + v * v) ** -1.5 for u in pixel(x, w) for v in pixel(y, h)) / (k * k)
        for y in range(h) for x in range(w)]
got = [px[3 * i] for i in range(w * h)]
if not all(math.isfinite(v) for v in px):
    print('a channel is not finite'); sys.exit()
n = w * h
res = [g - e for g, e in zip(got, want)]
mr = sum(res) / n
sd = math.sqrt(sum((r - mr) ** 2 for r in res) / max(1, n - 1))
mw = sum(want) / n
tol = 1e-3 * mw + 4 * sd / math.sqrt(n)
print('OK' if abs(mr) <= tol else f'mean {sum(got) / n:.6g}, want {mw:.6g} +- {tol:.3g} (residual sd {sd:.3g}, {n} pixels)')
PY
)
	if [ "$out" = OK ]; then pass; else fail "$1: $out"; fi
}

# 1. The plane y = 0, albedo rho = 0.8, seen from the light's own position
# straight down: a 2 degree view of the point below the light, and a 30 degree
# one where the cos^3 falloff shows
rho=0.8 d=2 W=100
cat > "$tmp/plane.scn" <<SCN
image 8 8
spp $spp
material white diffuse $rho $rho $rho
quad -10 0 -10  -10 0 10  10 0 10  10 0 -10 white
camera eye 0 $d 0 look 0 0 0 up 0 0 -1 fov 2
SCN
cat > "$tmp/plane.obj" <<OBJ
v -10 0 -10
v -10 0 10
v 10 0 10
v 10 0 -10
f 1 2 3 4
OBJ
g "$tmp/plane.scn" --quiet -o "$tmp/dark.pfm" > /dev/null 2> "$tmp/stderr"
rc=$?
check "without --light the plane has no light: exit 2 (exit $rc: $(cat "$tmp/stderr"))" [ "$rc" = 2 ]
# E = W / (4 pi d^2) and L = rho E / pi right below the light
E=$($PY -c "import math; print(repr($W / (4 * math.pi * $d * $d)))")
for m in whitted path; do
	render point-$m "$tmp/plane.scn" --method $m --light point 0,$d,0,$W
	point_near point-$m 2
	mean_near point-$m "$($PY -c "import math; print(repr($rho * $E / math.pi))")" 0.002
done
render point-wide "$tmp/plane.scn" --method whitted --light point 0,$d,0,$W --fov 30
point_near point-wide 30
# light tracing carries the light's power to the sensor by particles
render point-light "$tmp/plane.scn" --method light --light point 0,$d,0,$W --fov 30 --spp $((128 * spp))
point_near point-light 30
# the bare OBJ (its default grey is the same 0.8) with the camera from flags:
# the flag's light takes the automatic one's place
render point-obj "$tmp/plane.obj" --method whitted --spp $spp --eye 0,$d,0 --look 0,0,0 --up 0,0,-1 --fov 2 \
	--light point 0,$d,0,$W
point_near point-obj 2

# 2. The sky: one diffuse bounce into a uniform radiance Ls returns rho Ls,
# the plane seeing nothing but sky (and the rays that miss see Ls itself,
# pixels on the edge a mix of the two);
# added to the scene's env line
Ls=0.5
render sky "$tmp/plane.scn" --method path --light sky $Ls,$Ls,$Ls
mean_near sky "$($PY -c "print($rho * $Ls)")" 1e-6
{ cat "$tmp/plane.scn"; echo "env 0.25 0.25 0.25"; } > "$tmp/plane-env.scn"
render sky-env "$tmp/plane-env.scn" --method path --light sky $Ls,$Ls,$Ls
mean_near sky-env "$($PY -c "print($rho * ($Ls + 0.25))")" 1e-6
render sky-wide "$tmp/plane.scn" --method path --light sky $Ls,$Ls,$Ls --fov 170
out=$($PY - "$tmp/sky-wide.pfm" "$rho" "$Ls" <<'PY'
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
w, h, px = read_pfm(sys.argv[1])
rho, ls = float(sys.argv[2]), float(sys.argv[3])
# pixels on the plane's edge average the two
inside = all(rho * ls - 1e-6 <= v <= ls + 1e-6 for v in px)
ends = any(abs(v - rho * ls) < 1e-6 for v in px) and any(abs(v - ls) < 1e-6 for v in px)
print('OK' if inside and ends else f'values {sorted(set(px))[:6]}')
PY
)
check "a wide view sees rho Ls on the plane and Ls beside it ($out)" [ "$out" = OK ]

# 3. Two flags, two lights: the sum of the images of each (Whitted: direct
# light from point sources, no noise; to float rounding)
render one "$tmp/plane.scn" --method whitted --fov 60 --light point 0,$d,0,$W
render two "$tmp/plane.scn" --method whitted --fov 60 --light point 1.5,3,-0.5,40
render both "$tmp/plane.scn" --method whitted --fov 60 --light point 0,$d,0,$W --light point 1.5,3,-0.5,40
out=$($PY - "$tmp" <<'PY'
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
d = sys.argv[1]
a, b, c = (read_pfm(f'{d}/{n}.pfm')[2] for n in ('one', 'two', 'both'))
worst = max(abs(z - (x + y)) / max(1e-6, x + y) for x, y, z in zip(a, b, c))
differs = max(abs(x - y) for x, y in zip(a, b)) > 1e-3
print('OK' if worst < 1e-5 and differs else f'worst relative difference {worst:.3g}, lights differ: {differs}')
PY
)
check "--light twice renders the sum of one light each ($out)" [ "$out" = OK ]

# 4. Malformed values: one line naming the flag, exit 2, no image
bad() {
	local what=$1; shift
	rm -f "$tmp/bad.pfm"
	g "$tmp/plane.scn" --quiet "$@" -o "$tmp/bad.pfm" > /dev/null 2> "$tmp/stderr"
	local rc=$? lines
	lines=$(wc -l < "$tmp/stderr")
	if [ "$rc" = 2 ] && [ "$lines" = 1 ] && grep -q "^glint: --light" "$tmp/stderr" && [ ! -e "$tmp/bad.pfm" ]; then
		pass
	else
		fail "$what: exit $rc, $lines lines: $(head -c 300 "$tmp/stderr")"
	fi
}
bad "three numbers for a point" --light point 0,2,0
bad "five numbers for a point" --light point 0,2,0,1,1
bad "a word for a number" --light point 0,two,0,1
bad "an empty number" --light point 0,,0,1
bad "negative power" --light point 0,2,0,-1
bad "infinite power" --light point 0,2,0,inf
bad "beyond the coordinate bound" --light point 2e9,2,0,1
bad "two numbers for a sky" --light sky 1,1
bad "a negative sky" --light sky 1,-1,1
bad "an unknown kind" --light spot 0,2,0,1
bad "a comment in the value" --light point 0,2,0,1#x
bad "a good light, then a bad one" --light point 0,2,0,1 --light sky 1
g "$tmp/plane.scn" --quiet --light spot 0,2,0,1 -o "$tmp/bad.pfm" 2>&1 >/dev/null | grep -q "unknown light kind 'spot'"
check "an unknown kind is named" [ $? = 0 ]
done_tests
