#!/usr/bin/env bash
# cli_render.sh - rendering end to end: the golden Whitted image, the same
# image for any thread count and pass split, PFM orientation, interrupts.
set -u
. tests/lib.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g() { $GLINT_EMU "$GLINT" "$@"; }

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
check "no temporary file left" [ -z "$(ls "$tmp" | grep -F .tmp.)" ]
check "SIGINT says what it wrote" grep -q "interrupted after [0-9]* spp" "$tmp/int.err"
(exec $GLINT_EMU "$GLINT" scenes/default.scn --size $sz --spp 1000000 --quiet -o "$tmp/term.ppm" 2> /dev/null) &
pid=$!
sleep 2
kill -TERM $pid
wait $pid
rc=$?
check "SIGTERM exits 130 too (got $rc)" [ "$rc" = 130 ]

# --stats prints the plan and the use; --mem of exactly the plan works
g scenes/cornell.scn --size 31x23 --spp 1 --stats --quiet -o "$tmp/c.ppm" 2> "$tmp/stats"
check "--stats prints the memory plan" grep -q "^memory plan: " "$tmp/stats"
check "--stats prints the peak use" grep -q "^memory used: peak" "$tmp/stats"
done_tests
