#!/usr/bin/env bash
# cli_merge.sh - farm rendering end to end: an image rendered in parts
# (--tile K/N bands, a --region grid, parts run by GNU parallel on this
# machine) and joined by `glint merge` is bit-identical to a single run, in
# PFM, PPM and PNG; overlapping parts, missing parts, parts of another image
# size and bad --tile/--region values are exit-2 errors that write nothing.
# A part records its scene and every setting that changes its pixels: parts
# rendered with any one flag changed, of another scene, or of a scene whose
# OBJ/MTL changed, are refused naming the field; -j and --bvh do not count
# and a copy of the scene elsewhere merges. The regression inputs of
# tests/data (a 1x1 part claiming a 65536x65536 image, run under ulimit -v;
# NaN and Inf pixels; a v1 trailer; a PFM of scale 0 for merge and diff)
# are one-line exit-2 errors.
set -u
. tests/lib.sh
if ! g --help 2>/dev/null | grep -q -- '--tile' || ! g merge --help > /dev/null 2>&1; then
	skip "this glint has no --tile / glint merge yet"
	done_tests; exit
fi
scene=scenes/default.scn
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=61x47; else size=161x97; fi
W=${size%x*} H=${size#*x}
r() { g $scene --size $size --spp 3 --quiet "$@"; }

r -o "$tmp/full.pfm" && r -o "$tmp/full.ppm" && r -o "$tmp/full.png"
check "single run renders" [ -s "$tmp/full.pfm" ]

# bands: --tile K/N for a few N, merged in scrambled order
for n in 1 3 7; do
	parts=()
	for k in $(seq $n -1 1); do
		r --tile $k/$n -o "$tmp/t$n-$k.pfm" || fail "--tile $k/$n failed"
		parts+=("$tmp/t$n-$k.pfm")
	done
	g merge "${parts[@]}" -o "$tmp/m$n.pfm"
	check "$n bands merge bit-identical to one run (PFM)" cmp -s "$tmp/m$n.pfm" "$tmp/full.pfm"
done
# a part is a PFM of its band only (smaller than the whole)
check "a part holds only its region" [ "$(wc -c < "$tmp/t3-2.pfm")" -lt "$(wc -c < "$tmp/full.pfm")" ]
g merge "$tmp"/t3-*.pfm -o "$tmp/m3.ppm" && g merge "$tmp"/t3-*.pfm -o "$tmp/m3.png"
check "merged PPM is the single run's PPM" cmp -s "$tmp/m3.ppm" "$tmp/full.ppm"
check "merged PNG is the single run's PNG" cmp -s "$tmp/m3.png" "$tmp/full.png"

# a 2x2 grid of --region rectangles with odd splits, different thread counts
x=$((W / 3)) y=$((H / 2 + 1))
r --region 0,0,$x,$y -j 1 -o "$tmp/g1.pfm"
r --region $x,0,$W,$y -j 2 -o "$tmp/g2.pfm"
r --region 0,$y,$x,$H -j 3 -o "$tmp/g3.pfm"
r --region $x,$y,$W,$H -j 1 -o "$tmp/g4.pfm"
g merge "$tmp"/g4.pfm "$tmp"/g2.pfm "$tmp"/g1.pfm "$tmp"/g3.pfm -o "$tmp/grid.pfm"
check "2x2 --region grid merges bit-identical" cmp -s "$tmp/grid.pfm" "$tmp/full.pfm"

# GNU parallel on this machine, as the README shows for a farm
if command -v parallel > /dev/null 2>&1; then
	parallel --will-cite --halt now,fail=1 -j 2 \
		"$GLINT_EMU $GLINT $scene --size $size --spp 3 --quiet --tile {}/5 -o $tmp/par{}.pfm" ::: 1 2 3 4 5
	check "parallel ran 5 parts" [ "$(ls "$tmp"/par*.pfm 2> /dev/null | wc -l)" = 5 ]
	g merge "$tmp"/par*.pfm -o "$tmp/par.pfm"
	check "GNU parallel parts merge bit-identical" cmp -s "$tmp/par.pfm" "$tmp/full.pfm"
else
	skip "GNU parallel not installed (apt-get install parallel)"
fi

# errors: exit 2, one line, nothing written
err() { # what expected-substring command...
	local what=$1 want=$2; shift 2
	rm -f "$tmp/bad.pfm"
	"$@" 2> "$tmp/err"
	local rc=$?
	if [ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -qF -- "$want" "$tmp/err" && [ ! -e "$tmp/bad.pfm" ]; then
		pass
	else
		fail "$what: exit $rc, stderr: $(cat "$tmp/err")"
	fi
}
r --region 0,0,$((x + 5)),$H -o "$tmp/o1.pfm"
r --region $x,0,$W,$H -o "$tmp/o2.pfm"
err "overlapping parts" "$tmp/o2.pfm: region overlaps $tmp/o1.pfm" g merge "$tmp/o1.pfm" "$tmp/o2.pfm" -o "$tmp/bad.pfm"
err "missing band" "is in no part" g merge "$tmp/t3-1.pfm" "$tmp/t3-3.pfm" -o "$tmp/bad.pfm"
g $scene --size $((W + 1))x$H --spp 1 --quiet --tile 2/3 -o "$tmp/other.pfm"
err "part of another image size" "$((W + 1))x$H" g merge "$tmp/t3-1.pfm" "$tmp/other.pfm" "$tmp/t3-3.pfm" -o "$tmp/bad.pfm"
err "missing part file" "No such file" g merge "$tmp/t3-1.pfm" "$tmp/nope.pfm" -o "$tmp/bad.pfm"
err "merge without -o" "-o" g merge "$tmp/t3-1.pfm"

# every setting that changes the image is recorded: a part 2/2 rendered with
# one flag changed does not merge with part 1/2 (default.scn: whitted,
# depth 6, a regular grid of 3)
r --tile 1/2 -o "$tmp/s1.pfm"
r --tile 2/2 -o "$tmp/s2.pfm"
g merge "$tmp/s1.pfm" "$tmp/s2.pfm" -o "$tmp/s.pfm"
check "matching halves merge bit-identical" cmp -s "$tmp/s.pfm" "$tmp/full.pfm"
r --tile 2/2 -j 1 --bvh compact --bvh-quality medium -o "$tmp/s2b.pfm"
g merge "$tmp/s1.pfm" "$tmp/s2b.pfm" -o "$tmp/s.pfm"
check "-j, --bvh, --bvh-quality leave a part mergeable (same pixels)" cmp -s "$tmp/s.pfm" "$tmp/full.pfm"
field() { # field "mine vs theirs" flags...
	local f=$1 v=$2; shift 2
	r --tile 2/2 "$@" -o "$tmp/x.pfm" || fail "render with $*"
	err "part with $* against one without" "$tmp/x.pfm: part differs from $tmp/s1.pfm in $f: $v" \
		g merge "$tmp/s1.pfm" "$tmp/x.pfm" -o "$tmp/bad.pfm"
}
field spp "4 vs 3" --spp 4
field method "path vs whitted" --method path
field seed "2 vs 1" --seed 2
field sampler "halton vs regular" --sampler halton
field depth "3 vs 6" --depth 3
field light-select "uniform vs power" --light-select uniform
field filter "tent vs box" --filter tent
field adaptive "0.0500000007 vs 0" --adaptive 0.05
# (grid= differs only when --time stops a grid short of its count: test_merge.c)
check "a regular grid's count is recorded" grep -aq ' grid=3$' "$tmp/s1.pfm"
g $scene --size ${W}x$((H + 2)) --spp 3 --quiet --tile 2/2 -o "$tmp/x.pfm"
err "part of a taller image" "in image: ${W}x$((H + 2)) vs ${W}x$H" g merge "$tmp/s1.pfm" "$tmp/x.pfm" -o "$tmp/bad.pfm"
g scenes/whitted.scn --size $size --spp 3 --quiet --method whitted --sampler regular --depth 6 --tile 2/2 -o "$tmp/x.pfm"
err "half of another scene" "$tmp/x.pfm: part differs from $tmp/s1.pfm in scene: " \
	g merge "$tmp/s1.pfm" "$tmp/x.pfm" -o "$tmp/bad.pfm"

# the scene hash covers the OBJ and its MTL, not where they are
mkdir -p "$tmp/o1" "$tmp/o2"
cp tests/data/mats.obj tests/data/mats.mtl "$tmp/o1/"
cp tests/data/mats.obj tests/data/mats.mtl "$tmp/o2/"
o() { d=$1; shift; g "$tmp/$d/mats.obj" --size 24x16 --spp 2 --quiet "$@"; }
o o1 -o "$tmp/ow.pfm" && o o1 --tile 1/2 -o "$tmp/oa.pfm" && o o2 --tile 2/2 -o "$tmp/ob.pfm"
g merge "$tmp/oa.pfm" "$tmp/ob.pfm" -o "$tmp/om.pfm"
check "halves of two copies of a model merge bit-identical" cmp -s "$tmp/om.pfm" "$tmp/ow.pfm"
sed -i 's/^Kd 0.5 0.6 0.7$/Kd 0.5 0.6 0.8/' "$tmp/o2/mats.mtl"
o o2 --tile 2/2 -o "$tmp/ob.pfm"
err "a half whose MTL changed" "$tmp/ob.pfm: part differs from $tmp/oa.pfm in scene: " \
	g merge "$tmp/oa.pfm" "$tmp/ob.pfm" -o "$tmp/bad.pfm"
cp tests/data/mats.mtl "$tmp/o2/" && sed -i 's/^v 2 1 0$/v 2 1.5 0/' "$tmp/o2/mats.obj"
o o2 --tile 2/2 -o "$tmp/ob.pfm"
err "a half whose OBJ changed" "$tmp/ob.pfm: part differs from $tmp/oa.pfm in scene: " \
	g merge "$tmp/oa.pfm" "$tmp/ob.pfm" -o "$tmp/bad.pfm"

# regression inputs: refused from the headers, before any big allocation
# (under ulimit -v 200 MB: taking the claimed 48 GiB would fail with exit 1)
if [ -z "$GLINT_EMU" ] && (ulimit -v 204800 && g --version > /dev/null 2>&1); then
	lim() { (ulimit -v 204800 && "$@"); }
else
	skip "ulimit -v does not fit this glint (an emulator or sanitizer reserves more): huge parts run unbounded"
	lim() { "$@"; }
fi
err "1x1 v2 part claiming 65536x65536" "cover 1 of 4294967296 pixels of the 65536x65536 image; pixel 1,0 is in no part" \
	lim g merge tests/data/part_huge.pfm -o "$tmp/bad.pfm"
err "the fuzzer's 54-byte v1 part" "tests/data/part_v1_huge.pfm: part trailer v1 records no scene or settings" \
	lim g merge tests/data/part_v1_huge.pfm -o "$tmp/bad.pfm"
err "NaN pixel" "tests/data/part_nan.pfm: pixel 1,0 is not finite" g merge tests/data/part_nan.pfm -o "$tmp/bad.pfm"
err "-Inf pixel" "tests/data/part_inf.pfm: pixel 0,0 is not finite" g merge tests/data/part_inf.pfm -o "$tmp/bad.pfm"
err "merge of a scale-0 PFM" "tests/data/pfm_scale0.pfm: PFM scale is 0" g merge tests/data/pfm_scale0.pfm -o "$tmp/bad.pfm"
err "diff of a scale-0 PFM" "tests/data/pfm_scale0.pfm: PFM scale is 0" g diff tests/data/pfm_scale0.pfm "$tmp/full.pfm"
err "diff against a scale-0 PFM" "tests/data/pfm_scale0.pfm: PFM scale is 0" g diff "$tmp/full.pfm" tests/data/pfm_scale0.pfm
check "diff still reads PFMs and parts" sh -c "$GLINT_EMU '$GLINT' diff '$tmp/full.pfm' '$tmp/full.pfm' | grep -q 'rmse=0 '"

for bad in 0/3 4/3 3 x/y 1/0; do
	err "--tile $bad" "--tile" r --tile $bad -o "$tmp/bad.pfm"
done
for bad in 0,0,0,5 0,0,$((W + 1)),$H 1,2,3 a,b,c,d; do
	err "--region $bad" "--region" r --region $bad -o "$tmp/bad.pfm"
done
done_tests
