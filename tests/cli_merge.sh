#!/usr/bin/env bash
# cli_merge.sh - farm rendering end to end: an image rendered in parts
# (--tile K/N bands, a --region grid, parts run by GNU parallel on this
# machine) and joined by `glint merge` is bit-identical to a single run, in
# PFM, PPM and PNG; overlapping parts, missing parts, parts of another image
# size and bad --tile/--region values are exit-2 errors that write nothing.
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
for bad in 0/3 4/3 3 x/y 1/0; do
	err "--tile $bad" "--tile" r --tile $bad -o "$tmp/bad.pfm"
done
for bad in 0,0,0,5 0,0,$((W + 1)),$H 1,2,3 a,b,c,d; do
	err "--region $bad" "--region" r --region $bad -o "$tmp/bad.pfm"
done
done_tests
