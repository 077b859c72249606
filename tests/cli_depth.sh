#!/usr/bin/env bash
# cli_depth.sh - the depth limit: no depth a scene or the flag can ask for
# overflows the stack (Whitted and distribution ray tracing used to recurse
# and died with SIGSEGV past ~15000 bounces on an 8 MiB stack), deep chains
# add up to their closed forms, depth 0 shows what the camera ray hits, and
# a depth above the limit is a one-line usage error in the flag and the scene.
set -u
. tests/lib.sh
max=1048576   # SCENE_DEPTH_MAX (src/scene.h)
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=2x2 deep=20000; else size=8x6 deep=100000; fi
methods="whitted distrib path path-bsdf light"
differ() { ! cmp -s "$1" "$2"; }

# render NAME ARGS...: renders to $tmp/NAME.pfm, checks exit 0 and no stderr
render() {
	local name=$1; shift
	g "$@" --quiet -o "$tmp/$name.pfm" > "$tmp/stdout" 2> "$tmp/stderr"
	local rc=$?
	if [ "$rc" = 0 ] && [ ! -s "$tmp/stderr" ]; then pass; else fail "$name: exit $rc $(head -c 300 "$tmp/stderr")"; fi
}

# pfm_check 'EXPR' NAME...: every pixel of each image satisfies the python
# expression EXPR over (r, g, b), after every channel is checked finite and >= 0;
# near(r, g, b, C...) says (r, g, b) is one of the colours C to 1e-6 relative
pfm_check() {
	local expr=$1; shift
	while read -r line; do
		case "$line" in OK*) pass ;; *) fail "$line" ;; esac
	done < <($PY - "$tmp" "$expr" "$@" <<'PY'
import math, sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
d, expr = sys.argv[1], sys.argv[2]
for name in sys.argv[3:]:
    try:
        w, h, px = read_pfm(f'{d}/{name}.pfm')
    except (OSError, SystemExit) as e:
        print(f'{name}: no image ({e})'); continue
    bad = [v for v in px if not math.isfinite(v) or v < 0]
    if bad:
        print(f'{name}: {len(bad)} NaN, Inf or negative channels, e.g. {bad[:3]}'); continue
    near = lambda *v: any(all(abs(a - b) <= 1e-6 * max(1, abs(b)) for a, b in zip(v[:3], c)) for c in v[3:])
    off = [(i, px[3*i:3*i+3]) for i in range(w * h)
           if not eval(expr, {'math': math, 'near': near, **dict(zip('rgb', px[3*i:3*i+3]))})]
    print(f'OK {name}' if not off else f'{name}: {len(off)} of {w*h} pixels fail {expr}, e.g. pixel {off[0][0]} = {off[0][1]}')
PY
)
}

# 1. The camera at the centre of a closed mirror sphere of tint 1 that also
# emits E on both faces: every camera ray bounces along a diameter forever,
# and Whitted and distribution ray tracing add E at each of the depth + 1
# hits, L = (depth + 1) E to the bit (sums of small integers and quarters
# are exact in float). Light tracing estimates the same; the path tracers
# end paths by Russian roulette and must stay finite.
cat > "$tmp/mirror.scn" <<SCN
image ${size/x/ }
depth $deep
camera eye 0 0 0 look 0 0 -1 fov 60
material m mirror 1 1 1 emit 1 0.5 0.25 twosided
sphere 0 0 0 2 m
SCN
n=$((deep + 1))
for m in $methods; do
	render mirror-$m "$tmp/mirror.scn" --method $m -j 2
done
pfm_check "r == $n and g == $n * 0.5 and b == $n * 0.25" mirror-whitted mirror-distrib
pfm_check "abs(r - $n) < 0.01 * $n and abs(g - 0.5 * r) < 1e-3 * r" mirror-light
pfm_check "r > 0" mirror-path mirror-path-bsdf
# the flag at the limit, and the flag over the scene's line
m1=$((max + 1))
for m in whitted distrib; do
	render mirror-max-$m "$tmp/mirror.scn" --method $m --size 2x2 --depth $max -j 2
done
pfm_check "r == $m1 and g == $m1 * 0.5 and b == $m1 * 0.25" mirror-max-whitted mirror-max-distrib
for m in path path-bsdf light; do
	render mirror-max-$m "$tmp/mirror.scn" --method $m --size 2x2 --depth $max -j 2
done
pfm_check "r > 0" mirror-max-path mirror-max-path-bsdf mirror-max-light

# 2. The camera at the centre of a glass sphere under a uniform sky E: every
# ray leaves at normal incidence sooner or later (F = 0.04 per hit), Whitted
# splitting it at every hit: Whitted (which does not scale radiance by eta^2)
# sees E (1 - F^(depth+1)) = E, the others the radiance inside a dielectric,
# eta^2 E (Veach 1997, sec. 5.2).
cat > "$tmp/glass.scn" <<SCN
image ${size/x/ }
depth $deep
camera eye 0 0 0 look 0 0 -1 fov 60
env 0.25 0.5 1
material g glass 1.5
sphere 0 0 0 2 g
SCN
for m in $methods; do
	render glass-$m "$tmp/glass.scn" --method $m -j 2
done
pfm_check "abs(r - 0.25) < 1e-6 and abs(g - 0.5) < 1e-6 and abs(b - 1) < 1e-6" glass-whitted
pfm_check "abs(r - 0.5625) < 1e-3 and abs(g - 1.125) < 1e-3 and abs(b - 2.25) < 2e-3" \
	glass-distrib glass-path glass-path-bsdf glass-light

# 3. The hostile scene: the camera off centre inside a mirror
# and inside a glass sphere, with a lit diffuse ball and a lamp inside, at
# the depth limit: every method ends with a finite image.
for shell in "mirror 0.9 0.9 0.9" "glass 1.5"; do
	k=${shell%% *}
	cat > "$tmp/inside-$k.scn" <<SCN
image ${size/x/ }
depth $max
camera eye 0.2 0.1 0 look 0 0 -1 fov 60
env 0.2 0.3 0.4
material shell $shell
material red diffuse 0.8 0.1 0.1
material glossy glossy 0.2 0.2 0.2 0.7 0.7 0.7 exponent 200
material lamp emit 4 4 4
light point 0 0.5 0 10
sphere 0 0 0 2 shell
sphere 0.5 -0.6 -0.8 0.3 red
sphere -0.5 -0.5 0.5 0.3 glossy
sphere -0.6 0.7 0.6 0.2 lamp
SCN
	for m in $methods; do
		render inside-$k-$m "$tmp/inside-$k.scn" --method $m -j 2
		pfm_check "True" inside-$k-$m
	done
done

# 4. A 1 MiB stack (with -j 2 the worker thread keeps about 90 KiB of it
# beside its thread-local batches): the old recursion died here at depth
# 1000; the frames live off the C stack, so no depth reaches it.
# small NAME ARGS...: render NAME under a 1 MiB stack limit
small() {
	local name=$1; shift
	(ulimit -s 1024 && exec $GLINT_EMU "$GLINT" "$@" -j 2 --quiet -o "$tmp/$name.pfm") 2> "$tmp/stderr"
	local rc=$?
	check "1 MiB stack, $name: exit 0 (got $rc) $(head -c 200 "$tmp/stderr")" [ "$rc" = 0 ]
}
for m in whitted distrib; do
	small small-$m "$tmp/mirror.scn" --method $m
	small small-glass-$m "$tmp/inside-glass.scn" --method $m
done
pfm_check "r == $n and g == $n * 0.5 and b == $n * 0.25" small-whitted small-distrib
pfm_check "True" small-glass-whitted small-glass-distrib

# 5. Depth 0: only what the camera ray hits. A lamp, a floor lit by a point
# light, a mirror and a glass ball under a sky.
cat > "$tmp/zero.scn" <<'SCN'
image 24 18
camera eye 0 1 5 look 0 0.5 0 fov 50
env 0.1 0.2 0.3
material floor diffuse 0.8 0.8 0.8
material mirror mirror 0.9 0.9 0.9
material glass glass 1.5
material lamp emit 5 4 3
light point 0 4 2 200
quad -4 0 -4  -4 0 4  4 0 4  4 0 -4 floor
sphere -1 0.6 0 0.6 mirror
sphere 1 0.6 0 0.6 glass
quad -1 2 -2  1 2 -2  1 3.2 -2  -1 3.2 -2 lamp
SCN
# the same scene with the mirror and the glass turned into black diffuse
sed -e 's/^material mirror .*/material mirror diffuse 0 0 0/' -e 's/^material glass .*/material glass diffuse 0 0 0/' \
	"$tmp/zero.scn" > "$tmp/zero-black.scn"
sed 's/^image 24 18/&\ndepth 0/' "$tmp/zero.scn" > "$tmp/zero-line.scn"
for m in $methods; do
	render zero-$m "$tmp/zero.scn" --method $m --depth 0
	render zero-line-$m "$tmp/zero-line.scn" --method $m
	check "$m: the scene's depth 0 is --depth 0, to the bit" cmp -s "$tmp/zero-$m.pfm" "$tmp/zero-line-$m.pfm"
done
# path tracing: the emitters and the sky, nothing else (the lit floor and
# the balls are black); light tracing: no light off the floor either (its
# bottom rows see only the floor), where depth 1 lights it
render one-light "$tmp/zero.scn" --method light --depth 1
pfm_check "near(r, g, b, (0, 0, 0), (5, 4, 3), (0.1, 0.2, 0.3))" zero-path zero-path-bsdf
$PY - "$tmp" <<'PY' > "$tmp/zero-out"
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
d = sys.argv[1]
w, h, p = read_pfm(f'{d}/zero-path.pfm')
P = [tuple(p[3*i:3*i+3]) for i in range(w * h)]
print('lamp', sum(v == (5, 4, 3) for v in P), 'black', sum(v == (0, 0, 0) for v in P),
      'sky', sum(max(abs(a - b) for a, b in zip(v, (0.1, 0.2, 0.3))) < 1e-6 for v in P))
for name in ('zero-light', 'one-light'):
    w, h, l = read_pfm(f'{d}/{name}.pfm')
    print(name, max(l[3 * w * (h - 3):]), max(l))
PY
read -r _ lamp _ black _ sky < <(sed -n 1p "$tmp/zero-out")
check "path, depth 0: the lamp, the sky and black all show ($lamp, $sky, $black pixels)" \
	test "${lamp:-0}" -gt 0 -a "${sky:-0}" -gt 0 -a "${black:-0}" -gt 0
read -r _ floor0 all0 < <(sed -n 2p "$tmp/zero-out")
read -r _ floor1 _ < <(sed -n 3p "$tmp/zero-out")
check "light, depth 0: the floor is black ($floor0), the rest is not ($all0)" \
	$PY -c "import sys; sys.exit(not ($floor0 == 0 and $all0 > 0))"
check "light, depth 1: the floor is lit ($floor1)" $PY -c "import sys; sys.exit(not $floor1 > 0)"
# Whitted and distribution ray tracing: the first hit shaded by the lights
# and nothing seen in the mirror or through the glass: the image is that of
# the scene with both made black diffuse, to the bit
for m in whitted distrib; do
	render zero-black-$m "$tmp/zero-black.scn" --method $m
	check "$m, depth 0: mirror and glass show nothing, the rest is shaded" \
		cmp -s "$tmp/zero-$m.pfm" "$tmp/zero-black-$m.pfm"
	render one-$m "$tmp/zero.scn" --method $m --depth 1
	check "$m, depth 1: the mirror shows something" differ "$tmp/zero-$m.pfm" "$tmp/one-$m.pfm"
done

# 6. Above the limit, or not a count: one line, exit 2, no image.
expect_fail() {
	local name=$1 pat=$2; shift 2
	rm -f "$tmp/out.ppm"
	$GLINT_EMU "$GLINT" "$@" -o "$tmp/out.ppm" > "$tmp/stdout" 2> "$tmp/stderr"
	local rc=$?
	check "$name: exit 2 (got $rc)" [ "$rc" = 2 ]
	check "$name: one line on stderr" [ "$(wc -l < "$tmp/stderr")" = 1 ]
	check "$name: '$(cat "$tmp/stderr")' matches '$pat'" grep -qE -- "$pat" "$tmp/stderr"
	check "$name: no output file" [ ! -e "$tmp/out.ppm" ]
}
expect_fail "--depth above the limit" "^glint: --depth wants 0\.\.$max bounces, got: $m1 " \
	--depth $m1 "$tmp/zero.scn"
expect_fail "--depth -1" "^glint: --depth wants 0\.\.$max bounces, got: -1 " --depth -1 "$tmp/zero.scn"
expect_fail "--depth 8x" "^glint: --depth wants 0\.\.$max bounces, got: 8x " --depth 8x "$tmp/zero.scn"
printf 'image 8 8\ndepth %s\n' $m1 > "$tmp/deep.scn"
expect_fail "scene depth above the limit" "deep\.scn:2: depth must be between 0 and $max, got '$m1'" "$tmp/deep.scn"
printf 'image 8 8\ndepth -1\n' > "$tmp/neg.scn"
expect_fail "scene depth -1" "neg\.scn:2: depth must be between 0 and $max, got '-1'" "$tmp/neg.scn"

done_tests
