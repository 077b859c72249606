#!/usr/bin/env bash
# cli_claims.sh - the failure scenes' claims (README, "What each method gets
# right, and where it fails") as assertions on measured errors. Each image is
# compared with a reference of the same scene rendered with another seed, so
# that its noise is independent; every sample count is fixed, so every number
# is deterministic for a build and the margins below are factors of 3 or more
# over what was measured (the measurements are in the comments: 64x48 or
# 96x64, seed 1 against seed 7). The later scenes (hidden light, glossy to
# glossy and --clamp, light in glass, 10^4 lights, thin geometry) come first
# and size themselves down under an emulator; the first ones skip there.
set -u
. tests/lib.sh
claims() { $PY tests/claims.py "$@"; }
r() { g "$@" --quiet; }   # a render
field() { echo "$1" | cut -d: -f"$2"; }
# a < b * k, in floating point
lt() { $PY -c "import sys; a, b, k = map(float, sys.argv[1:]); sys.exit(0 if a < b * k else 1)" "$1" "$2" "${3:-1}"; }

# --- more failure scenes, and what --clamp trades. Every count is fixed,
# so every number is deterministic for a build; under an emulator the images
# are smaller and the references shorter (measured separately: the comments
# give native / emulated). Margins are factors of 3 or more where the
# quantity is an error, and stated bands where it is a mean.
E=${GLINT_EMULATED:-0}
sz() { [ "$E" = 1 ] && echo "$2" || echo "$1"; }   # native, emulated
# within (lo, hi), in floating point
inside() { $PY -c "import sys; v, lo, hi = map(float, sys.argv[1:]); sys.exit(0 if lo < v < hi else 1)" "$1" "$2" "$3"; }
# field k (colon-separated) of word n of a claims line
fk() { echo "$1" | tr ' ' '\n' | sed -n "$2p" | cut -d: -f"$3"; }

# A small lamp hidden from the camera (behind a low wall): the camera sees
# only what it lights. BSDF sampling alone must hit a sphere of radius 0.03
# by chance and leaves the room black; NEE samples it from every diffuse
# vertex. Measured at 16 spp: path relMSE 0.089 / 0.098, mean ratio 1.009 /
# 1.014; path-bsdf 0.50 / 0.51, mean ratio 0.0000 / 0.0000.
S=$(sz 64x48 32x24)
r scenes/fail_hiddenlight.scn --size $S --method path --spp "$(sz 1024 256)" --seed 7 -o "$tmp/hl-ref.pfm"
for m in path path-bsdf; do
	r scenes/fail_hiddenlight.scn --size $S --method $m --spp 16 -o "$tmp/hl-$m.pfm"
done
line=$(claims stats "$tmp/hl-ref.pfm" "$tmp/hl-path.pfm" "$tmp/hl-path-bsdf.pfm")
check "fail_hiddenlight: NEE (path, relMSE $(fk "$line" 1 1)) is 3x closer than BSDF sampling alone ($(fk "$line" 2 1))" \
	lt "$(fk "$line" 1 1)" "$(fk "$line" 2 1)" 0.333
check "fail_hiddenlight: path's mean is the reference's (ratio $(fk "$line" 1 2))" inside "$(fk "$line" 1 2)" 0.95 1.05
check "fail_hiddenlight: path-bsdf finds (almost) none of the hidden lamp's light (mean ratio $(fk "$line" 2 2))" \
	inside "$(fk "$line" 2 2)" -1 0.1

# Glossy to glossy (fail_glossy2.scn): a lamp small for the rough floor and
# large for the sharp panel. At 256 spp MIS is clean where BSDF sampling
# alone keeps the floor's highlight noisy and light sampling alone keeps
# fireflies from the sharp panel and misses half of the lamp's image in it.
# Measured (seed 1; seeds 2 and 3 in brackets): relMSE path 0.075 [0.20,
# 0.19], path-nee 14.6 [1.17, 0.64], path-bsdf 2.76 [3.05, 2.67];
# fireflies 0 / 6 / 35; path-nee's mean over the panel 0.55 [0.45, 0.52] of
# the reference. At 32x24 the lamp's image in the panel is under a pixel and
# the claims do not hold (light sampling alone is then the best), and 64x48
# takes minutes under an emulator: skipped there.
if [ "$E" = 1 ]; then
	skip "fail_glossy2: its claims need 64x48 at 256 spp and an 8192-spp reference (minutes under an emulator)"
else
S=64x48
r scenes/fail_glossy2.scn --size $S --method path --spp 8192 --seed 7 -o "$tmp/g-ref.pfm"
for m in path path-bsdf path-nee; do
	r scenes/fail_glossy2.scn --size $S --method $m --spp 256 -o "$tmp/g-$m.pfm"
done
line=$(claims stats "$tmp/g-ref.pfm" "$tmp/g-path.pfm" "$tmp/g-path-nee.pfm" "$tmp/g-path-bsdf.pfm")
check "fail_glossy2: MIS (relMSE $(fk "$line" 1 1)) is 3x closer than light sampling alone ($(fk "$line" 2 1)) at 256 spp" \
	lt "$(fk "$line" 1 1)" "$(fk "$line" 2 1)" 0.333
check "fail_glossy2: MIS is 3x closer than BSDF sampling alone ($(fk "$line" 3 1))" \
	lt "$(fk "$line" 1 1)" "$(fk "$line" 3 1)" 0.333
check "fail_glossy2: MIS has fewer fireflies ($(fk "$line" 1 3)) than either (nee $(fk "$line" 2 3), bsdf $(fk "$line" 3 3))" \
	eval 'lt "$(fk "$line" 1 3)" "$(fk "$line" 2 3)" && lt "$(fk "$line" 1 3)" "$(fk "$line" 3 3)"'
read -r _ count _ nee _ < <(claims plates scenes/fail_glossy2.scn panel "$tmp/g-ref.pfm" "$tmp/g-path.pfm" "$tmp/g-path-nee.pfm")
check "fail_glossy2: on the sharp panel ($count px) light sampling alone still misses a fifth or more of the light (mean ratio $(field "$nee" 2))" \
	inside "$(field "$nee" 2)" 0 0.8

# --clamp's bad values: one line, exit 2, nothing written
for v in 0 -1 nan inf 1e31 x; do
	g scenes/fail_glossy2.scn --size 8x6 --spp 1 --clamp "$v" -o "$tmp/bad.pfm" 2> "$tmp/bad.err"
	rc=$?
	check "--clamp $v: exit 2 (got $rc), one line, no image" \
		eval '[ "$rc" = 2 ] && [ "$(wc -l < "$tmp/bad.err")" = 1 ] && grep -q -- "--clamp" "$tmp/bad.err" && [ ! -e "$tmp/bad.pfm" ]'
done
g scenes/fail_glossy2.scn --size 8x6 --spp 1 --clamp 4 --tile 1/2 -o "$tmp/bad.pfm" 2> "$tmp/bad.err"
rc=$?
check "--clamp with --tile: exit 2 (got $rc), no part" eval '[ "$rc" = 2 ] && [ ! -e "$tmp/bad.pfm" ]'

# --clamp 400 (the lamp's own radiance: nothing seen directly is cut) on the
# firefly-prone method: the fireflies go, and a share of the energy with
# them, which more samples do not bring back (a bias, not noise). Measured
# (path-nee): relMSE at 16 spp 23.9 unclamped, 0.130 clamped; max pixel
# error 34451 / 77; mean ratio to the reference clamped 0.922 at 16 spp and
# 0.920 at 1024 spp (8 % of the image's energy lost: 17 % of the floor's,
# 56 % of the panel's), unclamped 1.0008 at 1024 spp.
r scenes/fail_glossy2.scn --size $S --method path-nee --spp 16 -o "$tmp/gc-off16.pfm"
r scenes/fail_glossy2.scn --size $S --method path-nee --spp 16 --clamp 400 -o "$tmp/gc-on16.pfm"
r scenes/fail_glossy2.scn --size $S --method path-nee --spp 1024 -o "$tmp/gc-off.pfm"
r scenes/fail_glossy2.scn --size $S --method path-nee --spp 1024 --clamp 400 -o "$tmp/gc-on.pfm"
line=$(claims stats "$tmp/g-ref.pfm" "$tmp/gc-off16.pfm" "$tmp/gc-on16.pfm" "$tmp/gc-off.pfm" "$tmp/gc-on.pfm")
check "fail_glossy2 --clamp 400: relMSE at 16 spp falls 10x ($(fk "$line" 1 1) to $(fk "$line" 2 1))" \
	lt "$(fk "$line" 2 1)" "$(fk "$line" 1 1)" 0.1
check "fail_glossy2 --clamp 400: the largest pixel error falls 10x ($(fk "$line" 1 4) to $(fk "$line" 2 4))" \
	lt "$(fk "$line" 2 4)" "$(fk "$line" 1 4)" 0.1
check "fail_glossy2 --clamp 400: energy is lost (mean ratio $(fk "$line" 4 2) at 1024 spp)" inside "$(fk "$line" 4 2)" 0.85 0.97
check "fail_glossy2 --clamp 400: and stays lost with 64x the samples (16 spp: $(fk "$line" 2 2))" \
	lt "$($PY -c "print(abs($(fk "$line" 2 2) - $(fk "$line" 4 2)))")" 0.02
check "fail_glossy2: without the clamp the mean converges (ratio $(fk "$line" 3 2))" inside "$(fk "$line" 3 2)" 0.95 1.05
fi

# A lamp inside a glass ball: every shadow ray meets the glass, so NEE
# contributes nothing; only BSDF-sampled paths through the glass, and
# particles refracted out of it, carry the light. path and path-nee are the
# same image bits (no NEE sample survives; a BSDF hit after the glass's delta
# lobe is weighted 1); path and path-bsdf converge, slowly (the floor is all
# caustic); light tracing converges fast; distrib leaves the floor black.
# Measured on the floor: light 16 spp relMSE 0.096 / 0.107; path 16 spp 3.71
# / 3.28; mean ratio at 256 spp path 1.003 / 1.054, path-bsdf 0.983 /
# 0.991; distrib 0.0000.
S=$(sz 64x48 32x24)
r scenes/fail_glasslight.scn --size $S --method light --spp "$(sz 1024 256)" --seed 7 -o "$tmp/gl-ref.pfm"
for m in light path path-nee distrib; do
	r scenes/fail_glasslight.scn --size $S --method $m --spp 16 -o "$tmp/gl-$m.pfm"
done
for m in path path-bsdf; do
	r scenes/fail_glasslight.scn --size $S --method $m --spp 256 -o "$tmp/gl-$m-256.pfm"
done
check "fail_glasslight: path and path-nee are the same image (no NEE sample gets through the glass)" \
	cmp -s "$tmp/gl-path.pfm" "$tmp/gl-path-nee.pfm"
read -r _ count light path distrib p256 b256 < <(claims plates scenes/fail_glasslight.scn floor "$tmp/gl-ref.pfm" \
	"$tmp/gl-light.pfm" "$tmp/gl-path.pfm" "$tmp/gl-distrib.pfm" "$tmp/gl-path-256.pfm" "$tmp/gl-path-bsdf-256.pfm")
check "fail_glasslight: on the floor ($count px) light tracing (relMSE $(field "$light" 1)) is 10x closer than path ($(field "$path" 1)) at 16 spp" \
	lt "$(field "$light" 1)" "$(field "$path" 1)" 0.1
check "fail_glasslight: path converges to light tracing's floor (256 spp, mean ratio $(field "$p256" 2))" inside "$(field "$p256" 2)" 0.9 1.1
check "fail_glasslight: path-bsdf too (256 spp, mean ratio $(field "$b256" 2))" inside "$(field "$b256" 2)" 0.9 1.1
check "fail_glasslight: distrib (NEE from diffuse vertices only) leaves the floor black (mean ratio $(field "$distrib" 2))" \
	inside "$(field "$distrib" 2)" -1 0.01

# 10^4 small lamps (written by glint chart --write-lights: 100 of them 100x
# brighter, half the power). Uniform selection gives the bright ones 1 % of
# the shadow rays, power selection half; all lights at every vertex is clean
# at 1 spp and traces 10^4 shadow rays a vertex. The light table is linear in
# the count. Measured: relMSE uniform 16 spp 6.90 / 29.6, power 16 spp 0.478
# / 0.727, all 1 spp 0.0265 / 0.0745; rays a sample: power 2.3, all 14200;
# lights 0.69 MiB (72 B a light).
S=$(sz 48x36 24x18)
g chart --write-lights "$tmp/l10k.scn"
check "chart --write-lights writes 10^4 lamps" [ "$(grep -c '^quad .* \(dim\|bright\)$' "$tmp/l10k.scn")" = 10000 ]
r "$tmp/l10k.scn" --size $S --spp "$(sz 1024 256)" --seed 7 -o "$tmp/l-ref.pfm"
for sel in uniform power; do
	g "$tmp/l10k.scn" --size $S --spp 16 --light-select $sel --stats -o "$tmp/l-$sel.pfm" 2> "$tmp/l-$sel.err"
done
g "$tmp/l10k.scn" --size $S --spp 1 --light-select all --stats -o "$tmp/l-all.pfm" 2> "$tmp/l-all.err"
read -r uni pow all < <(claims relmse "$tmp/l-ref.pfm" "$tmp/l-uniform.pfm" "$tmp/l-power.pfm" "$tmp/l-all.pfm")
check "fail_lights10k: uniform selection (relMSE $uni) is 3x further than power selection ($pow) at 16 spp" lt "$pow" "$uni" 0.333
check "fail_lights10k: all lights at 1 spp ($all) beat power selection at 16 spp ($pow)" lt "$all" "$pow" 0.333
# rays a sample from the --stats line: Mrays/s x seconds / (pixels x spp)
rays() { sed -n 's/^render: .*, \([0-9]*\) spp in .*passes, \([0-9.]*\) s .*, \([0-9.]*\) Mrays\/s.*/\1 \2 \3/p' "$1"; }
px=$(echo $S | tr x '*')
rp=$($PY -c "import sys; spp, s, r = map(float, sys.argv[1:]); print(r * 1e6 * s / ($px * spp))" $(rays "$tmp/l-power.err"))
ra=$($PY -c "import sys; spp, s, r = map(float, sys.argv[1:]); print(r * 1e6 * s / ($px * spp))" $(rays "$tmp/l-all.err"))
check "fail_lights10k: all traces 1000x the rays of power selection a sample ($ra against $rp)" lt "$rp" "$ra" 0.001
mb=$(sed -n 's/.*reused by lights \([0-9.]*\) MiB.*/\1/p' "$tmp/l-power.err")
check "fail_lights10k: the light table holds 10^4 lights in at most 128 bytes each ($mb MiB)" \
	lt "$mb" "$($PY -c "print(128 * 1e4 / 1048576)")"

# Thin geometry: walls of no thickness between a 1 MW point light (1 mm
# outside, in a corner) and a furnace room, and a 0.1 mm slab seen edge-on:
# every pixel converges to 2 (Le/(1-rho)). With uniform selection 1 of 13
# shadow rays aims at the point light, through the wall. Measured at 256 /
# 64 spp: path mean 1.99941 / 1.99498, pixels in [1.913, 2.157] / [1.863,
# 2.230]; path-bsdf 2.00042 / 2.0001; path-nee 1.99613 / 1.98484; no NaN,
# nothing dropped.
S=$(sz 64x48 32x24)
for m in path path-bsdf path-nee; do
	g scenes/fail_thin.scn --size $S --method $m --light-select uniform --spp "$(sz 256 64)" --stats \
		-o "$tmp/t-$m.pfm" 2> "$tmp/t-$m.err"
	read -r mean lo hi nan < <(claims range "$tmp/t-$m.pfm")
	check "fail_thin $m: nothing dropped, no NaN ($nan)" eval 'grep -q "^dropped: 0 samples" "$tmp/t-$m.err" && [ "$nan" = 0 ]'
	tol=0.01; [ $m = path-nee ] && tol=0.04   # measured 1.99613 / 1.98484: NEE's heavy tail
	check "fail_thin $m: the mean is the furnace's 2 ($mean)" inside "$mean" "$($PY -c "print(2 - $tol)")" "$($PY -c "print(2 + $tol)")"
	# light sampling alone has the furnace's own corner fireflies (NEE's
	# 1/r^2 at the walls' joints, seed-dependent): only its mean is asserted
	[ $m = path-nee ] || check "fail_thin $m: every pixel within 25 % of 2 (no leak, no dark slab: $lo .. $hi)" \
		eval 'inside "$lo" 1.5 2.5 && inside "$hi" 1.5 2.5'
done

# A sphere light of radius 3 with all but a cap 0.05 high above the ceiling
# (fail_spherecap.scn): NEE samples the sphere's whole cone, so most shadow
# rays end on the ceiling; BSDF sampling finds the cap by its solid angle
# alone. Measured at 16 spp, 64x48 / 32x24 (seeds 1, 2, 3): occluded 95.4 %
# / 95.4 %; relMSE path 0.342 0.372 0.373 / 0.329 0.366 0.385, path-nee
# 0.379 0.419 0.415 / 0.364 0.410 0.426, path-bsdf 2.59 2.75 2.63 / 2.59
# 3.34 2.40; mean ratios within 1.5 %.
S=$(sz 64x48 32x24)
r scenes/fail_spherecap.scn --size $S --method path --spp "$(sz 2048 512)" --seed 7 -o "$tmp/sc-ref.pfm"
for m in path path-nee path-bsdf; do
	g scenes/fail_spherecap.scn --size $S --method $m --spp 16 --stats -o "$tmp/sc-$m.pfm" 2> "$tmp/sc-$m.err"
done
occ() { sed -n 's/^shadow rays: \([0-9]*\), occluded: \([0-9]*\) .*/\1 \2/p' "$1"; }
read -r nsh nocc < <(occ "$tmp/sc-path-nee.err")
check "fail_spherecap: --stats counts the shadow rays (${nsh:-none}) and the occluded ones (${nocc:-none})" \
	eval '[ -n "$nsh" ] && [ "$nsh" -gt 0 ] && [ -n "$nocc" ] && [ "$nocc" -le "$nsh" ]'
check "fail_spherecap: more than 80 % of NEE's shadow rays end on the ceiling ($nocc of $nsh)" lt "$nsh" "$nocc" 1.25
check "fail_spherecap: path (MIS) and path-nee trace the same shadow rays ($(occ "$tmp/sc-path.err"))" \
	[ "$(occ "$tmp/sc-path.err")" = "$nsh $nocc" ]
check "fail_spherecap: path-bsdf traces no shadow rays ($(occ "$tmp/sc-path-bsdf.err"))" [ "$(occ "$tmp/sc-path-bsdf.err")" = "0 0" ]
line=$(claims stats "$tmp/sc-ref.pfm" "$tmp/sc-path.pfm" "$tmp/sc-path-nee.pfm" "$tmp/sc-path-bsdf.pfm")
check "fail_spherecap: MIS (relMSE $(fk "$line" 1 1)) is closer than light sampling alone ($(fk "$line" 2 1)) at 16 spp" \
	lt "$(fk "$line" 1 1)" "$(fk "$line" 2 1)"
check "fail_spherecap: BSDF sampling alone ($(fk "$line" 3 1)) is 3x further than MIS, wasted shadow rays and all" \
	lt "$(fk "$line" 1 1)" "$(fk "$line" 3 1)" 0.333
for k in 1 2 3; do
	check "fail_spherecap: image $k's mean is the reference's (ratio $(fk "$line" $k 2))" inside "$(fk "$line" $k 2)" 0.95 1.05
done

# Thin bars against the sample pattern (fail_moire.scn): 71 emissive bars
# 1/40 of a pixel wide, 0.92 pixels apart at 64x48, seen directly. Each
# sampler at 64 and 256 spp against a 4096-spp Sobol reference (seed 7).
# Structure: the correlation of a pixel's error with the pixel's below
# (claims.py structure); the regular grid puts the same columns in every
# pixel, so its error is the same down each column (a Moire of vertical
# stripes, 12 pixels apart). Convergence: relMSE(64) / relMSE(256), 4 for
# independent samples. Measured (seed 1; seeds 2 and 3 within 10 %): relMSE
# at 64 / 256 spp and correlation: regular 0.222 / 0.103, 1.0000; random
# 0.0412 / 0.00998, -0.02; jitter 0.0330 / 0.00673, 0.00; halton 0.00809
# / 0.000529, -0.03; sobol 0.00861 / 0.000511, -0.005; blue 0.00955 /
# 0.000590, -0.03. Jitter's strata are sqrt(spp) columns wide, so against
# vertical bars it is hardly better than random; the (0,2)-sequences are
# stratified in each axis alone too and converge about as spp^-2. The same
# size under an emulator, with a 1024-spp reference (these are camera rays
# only; the claims hold with it natively too: sobol at 256 spp 0.000511 -> 0.000541).
S=64x48
r scenes/fail_moire.scn --size $S --sampler sobol --spp "$(sz 4096 1024)" --seed 7 -o "$tmp/mo-ref.pfm"
for k in regular random jitter halton sobol blue; do
	for n in 64 256; do
		r scenes/fail_moire.scn --size $S --sampler $k --spp $n -o "$tmp/mo-$k-$n.pfm"
	done
	read -r a b < <(claims structure "$tmp/mo-ref.pfm" "$tmp/mo-$k-64.pfm" "$tmp/mo-$k-256.pfm")
	eval "mo_$k=\"\$(field \$a 1) \$(field \$b 1) \$(field \$b 2)\""
done
set -- $mo_regular; reg64=$1 reg256=$2 regc=$3
set -- $mo_random; rnd64=$1 rnd256=$2
check "fail_moire: the regular grid's error repeats down the columns (correlation $regc)" inside "$regc" 0.9 1.0001
for k in random jitter halton sobol blue; do
	eval "set -- \$mo_$k"
	check "fail_moire $k: its error is not structured (correlation $3)" inside "$3" -0.3 0.3
done
check "fail_moire: regular's relMSE falls less than 3x from 64 to 256 spp ($reg64 -> $reg256), random's more ($rnd64 -> $rnd256)" \
	eval 'lt "$reg64" "$reg256" 3 && lt "$rnd256" "$rnd64" 0.333'
check "fail_moire: at 256 spp regular ($reg256) is 3x further than random ($rnd256)" lt "$rnd256" "$reg256" 0.333
set -- $mo_jitter
check "fail_moire: jitter ($2) is closer than random ($rnd256) at 256 spp" lt "$2" "$rnd256"
for k in halton sobol blue; do
	eval "set -- \$mo_$k"
	check "fail_moire $k: relMSE falls more than 8x from 64 to 256 spp ($1 -> $2; random 4x)" lt "$2" "$1" 0.125
	check "fail_moire $k: 3x closer than jitter at 256 spp ($2 against $(echo $mo_jitter | cut -d' ' -f2))" \
		lt "$2" "$(echo $mo_jitter | cut -d' ' -f2)" 0.333
done

# --- the first failure scenes: not sized for an emulator
if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	skip "the first failure scenes' claims are about light transport, the same on every ISA; they take minutes under an emulator"
	done_tests; exit
fi

# BSDF sampling alone misses a small light; NEE finds it. Measured: path
# 0.0078, path-bsdf 10150.
S=64x48
r scenes/fail_tinylight.scn --size $S --method path --spp 1024 --seed 7 -o "$tmp/tl-ref.pfm"
r scenes/fail_tinylight.scn --size $S --method path --spp 16 -o "$tmp/tl-path.pfm"
r scenes/fail_tinylight.scn --size $S --method path-bsdf --spp 16 -o "$tmp/tl-bsdf.pfm"
set -- $(claims relmse "$tmp/tl-ref.pfm" "$tmp/tl-path.pfm" "$tmp/tl-bsdf.pfm")
check "fail_tinylight: path-bsdf's relMSE ($2) is at least 10x path's ($1) at 16 spp" lt "$1" "$2" 0.1

# With many weak lights and one strong one, uniform selection wastes its
# shadow rays; power-proportional selection does not. Measured: uniform
# 0.0181, power 0.00225, all 0.00057.
r scenes/fail_manylights.scn --size $S --method path --spp 1024 --seed 7 -o "$tmp/ml-ref.pfm"
for sel in uniform power all; do
	r scenes/fail_manylights.scn --size $S --method path --light-select $sel --spp 16 -o "$tmp/ml-$sel.pfm"
done
set -- $(claims relmse "$tmp/ml-ref.pfm" "$tmp/ml-uniform.pfm" "$tmp/ml-power.pfm" "$tmp/ml-all.pfm")
check "fail_manylights: uniform selection's relMSE ($1) is at least 3x power's ($2)" lt "$2" "$1" 0.333
check "fail_manylights: every light at each vertex ($3) beats power selection ($2)" lt "$3" "$2"

# Veach's plates: light sampling alone fails on the sharp plates under the
# big lights, BSDF sampling alone on the rough plates under the small ones;
# MIS is within 1.2x of the better single strategy on every plate and better
# than both on the image. Measured (relMSE, MIS / BSDF / NEE): p0 0.039 /
# 30.6 / 0.27, p1 0.21 / 2.1 / 19.8, p2 0.78 / 1.18 / 11.2, p3 1.08 / 12.9 /
# 3.7; the image 0.25 / 3.7 / 1.5.
S=96x64
r scenes/veach-mis.scn --size $S --method path --spp 512 --seed 7 -o "$tmp/v-ref.pfm"
for m in path path-bsdf path-nee; do
	r scenes/veach-mis.scn --size $S --method $m --spp 16 -o "$tmp/v-$m.pfm"
done
n=0
while read -r plate count mis bsdf nee; do
	n=$((n + 1))
	mis=$(field "$mis" 1); bsdf=$(field "$bsdf" 1); nee=$(field "$nee" 1)
	best=$($PY -c "print(min($bsdf, $nee))")
	check "veach-mis plate $plate ($count px): MIS $mis within 1.2x of the better single strategy ($best; bsdf $bsdf, nee $nee)" \
		lt "$mis" "$best" 1.2
done < <(claims plates scenes/veach-mis.scn p "$tmp/v-ref.pfm" "$tmp/v-path.pfm" "$tmp/v-path-bsdf.pfm" "$tmp/v-path-nee.pfm")
check "veach-mis: the four plates were found in the image ($n)" [ "$n" = 4 ]
read -r mis bsdf nee < <(claims relmse "$tmp/v-ref.pfm" "$tmp/v-path.pfm" "$tmp/v-path-bsdf.pfm" "$tmp/v-path-nee.pfm")
check "veach-mis: MIS ($mis) beats BSDF sampling ($bsdf) and light sampling ($nee) on the image" \
	eval 'lt "$mis" "$bsdf" && lt "$mis" "$nee"'

# Light tracing cannot see diffuse surfaces in a mirror (a specular vertex
# next to the pinhole, which no particle reaches): in the mirror it shows
# exactly what a depth-1 path tracer does (the emitters seen in it) and
# misses the mirrored floor and wall, which the full path-traced image has.
# Measured: light / depth-1 0.990, full path / depth 1 2.08; on the floor
# light / path 1.017.
S=96x72
r scenes/fail_mirror.scn --size $S --method path --spp 512 --seed 7 -o "$tmp/m-ref.pfm"
r scenes/fail_mirror.scn --size $S --method path --depth 1 --spp 256 --seed 7 -o "$tmp/m-d1.pfm"
r scenes/fail_mirror.scn --size $S --method light --spp 64 -o "$tmp/m-light.pfm"
read -r _ count lt_d1 ref_d1 < <(claims plates scenes/fail_mirror.scn mirror "$tmp/m-d1.pfm" "$tmp/m-light.pfm" "$tmp/m-ref.pfm")
ratio=$(field "$lt_d1" 2); full=$(field "$ref_d1" 2)
check "fail_mirror: in the mirror ($count px) light tracing is the depth-1 image (mean ratio $ratio)" lt "$($PY -c "print(abs($ratio - 1))")" 0.03
check "fail_mirror: and misses the mirrored diffuse surfaces (the full image is ${full}x it)" lt 1.5 "$full"
read -r _ count floor < <(claims plates scenes/fail_mirror.scn floor "$tmp/m-ref.pfm" "$tmp/m-light.pfm")
ratio=$(field "$floor" 2)
check "fail_mirror: on the floor ($count px) light tracing agrees with path tracing (mean ratio $ratio)" lt "$($PY -c "print(abs($ratio - 1))")" 0.05

# Caustics through glass: path tracing finds the small light through the
# sphere only by chance, light tracing by construction. Over the caustic
# (the pixels a third, light-traced render puts above 1), light tracing is 10x
# closer than path tracing at equal samples (light tracing costs about 1.3x
# path tracing's time per sample here). Measured at 64x48: path 64 spp
# relMSE 0.948; light 16 spp 0.134 (96x72: path 16 spp 0.968, its mean 1.4%
# of the reference's, light 0.067, 94%).
S=64x48
r scenes/fail_caustic.scn --size $S --method light --spp 1024 --seed 7 -o "$tmp/c-ref.pfm"
r scenes/fail_caustic.scn --size $S --method light --spp 256 --seed 9 -o "$tmp/c-mask.pfm"
r scenes/fail_caustic.scn --size $S --method path --spp 64 -o "$tmp/c-path.pfm"
r scenes/fail_caustic.scn --size $S --method light --spp 64 -o "$tmp/c-light.pfm"
read -r count path light < <(claims region "$tmp/c-mask.pfm" 1 "$tmp/c-ref.pfm" "$tmp/c-path.pfm" "$tmp/c-light.pfm")
check "fail_caustic: the caustic covers pixels ($count)" [ "$count" -ge 3 ]
check "fail_caustic: in the caustic light tracing (relMSE $(field "$light" 1)) is 10x closer than path tracing ($(field "$path" 1)) at 64 spp" \
	lt "$(field "$light" 1)" "$(field "$path" 1)" 0.1
done_tests
