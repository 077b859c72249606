#!/usr/bin/env bash
# cli_claims.sh - the failure scenes' claims (README, "What each method gets
# right, and where it fails") as assertions on measured errors. Each image is
# compared with a reference of the same scene rendered with another seed, so
# that its noise is independent; every sample count is fixed, so every number
# is deterministic for a build and the margins below are factors of 3 or more
# over what was measured (the measurements are in the comments: 64x48 or
# 96x64, seed 1 against seed 7).
set -u
. tests/lib.sh
if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	skip "the failure-scene claims are about light transport, the same on every ISA; they take minutes under an emulator"
	done_tests; exit
fi
claims() { $PY tests/claims.py "$@"; }
r() { g "$@" --quiet; }   # a render
field() { echo "$1" | cut -d: -f"$2"; }
# a < b * k, in floating point
lt() { $PY -c "import sys; a, b, k = map(float, sys.argv[1:]); sys.exit(0 if a < b * k else 1)" "$1" "$2" "${3:-1}"; }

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
