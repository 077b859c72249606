#!/usr/bin/env bash
# cli_dropped.sh - samples dropped as NaN or infinite: --stats counts them,
# and every scene in scenes/ drops none, with every method (tiny renders).
set -u
. tests/lib.sh

if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=8x6 spp=1; else size=16x12 spp=2; fi
# dropped N: the count --stats printed (empty when the line is missing)
dropped() { sed -n 's/^dropped: \([0-9]*\) samples counted as black.*/\1/p' "$tmp/stderr"; }

for scn in scenes/*.scn; do
	for m in whitted distrib path path-bsdf path-nee light; do
		g "$scn" --method "$m" --size "$size" --spp "$spp" --stats --quiet -o "$tmp/out.pfm" > /dev/null 2> "$tmp/stderr"
		rc=$? n=$(dropped)
		check "$scn --method $m: exit 0 (got $rc)" [ "$rc" = 0 ]
		check "$scn --method $m: no sample dropped (got '${n}')" [ "$n" = 0 ]
	done
done

# a 3e38 W light 1 mm above a quad overflows near its foot: the count sees it
for m in path light; do
	g tests/data/hot.scn --method "$m" --stats --quiet -o "$tmp/out.pfm" > /dev/null 2> "$tmp/stderr"
	rc=$? n=$(dropped)
	check "hot.scn --method $m: exit 0 (got $rc)" [ "$rc" = 0 ]
	check "hot.scn --method $m: dropped samples counted (got '${n}')" [ "${n:-0}" -gt 0 ]
	check "hot.scn --method $m: at most one per sample (got '${n}')" [ "${n:-0}" -le 64 ]
done

# light tracing's fixed-point film saturates instead of wrapping: a room lit
# a billion times too brightly for it loses splats (counted) but no pixel
# turns negative (it wrapped to -7.5e6 before)
g tests/data/bright.scn --method light --stats --quiet -o "$tmp/out.pfm" > /dev/null 2> "$tmp/stderr"
rc=$? n=$(dropped)
check "bright.scn --method light: exit 0 (got $rc)" [ "$rc" = 0 ]
check "bright.scn --method light: saturated splats counted (got '${n}')" [ "${n:-0}" -gt 0 ]
neg=$($PY - "$tmp/out.pfm" <<'PYEOF'
import struct, sys
d = open(sys.argv[1], 'rb').read()
head, dims, scale, data = d.split(b'\n', 3)
w, h = map(int, dims.split())
v = struct.unpack(('<' if float(scale) < 0 else '>') + '%df' % (3 * w * h), data[:12 * w * h])
print(sum(1 for x in v if not x >= 0.0))
PYEOF
)
check "bright.scn --method light: no negative or NaN pixel (got ${neg})" [ "$neg" = 0 ]
done_tests
