#!/usr/bin/env bash
# cli_tonemap.sh - --exposure and --tonemap: the 8-bit outputs (PPM, PNG)
# are the PFM's radiance times 2^EV through the named curve, then sRGB, as
# recomputed here from the curves' published formulas (within one code for
# float against double rounding); the defaults change no byte; PFM and EXR
# stay linear.
set -u
. tests/lib.sh
sz=37x23
g scenes/cornell.scn --size $sz --spp 4 --quiet -o "$tmp/lin.pfm"
g scenes/cornell.scn --size $sz --spp 4 --quiet -o "$tmp/plain.ppm"
g scenes/cornell.scn --size $sz --spp 4 --quiet --exposure 0 --tonemap clip -o "$tmp/clip0.ppm"
check "--exposure 0 --tonemap clip changes no byte" cmp -s "$tmp/plain.ppm" "$tmp/clip0.ppm"
g scenes/cornell.scn --size $sz --spp 4 --quiet --exposure 3 --tonemap aces -o "$tmp/lin3.pfm"
check "PFM stays linear under --exposure and --tonemap" cmp -s "$tmp/lin.pfm" "$tmp/lin3.pfm"
for t in clip reinhard aces; do
	for ev in -1.5 0 2 6; do
		g scenes/cornell.scn --size $sz --spp 4 --quiet --exposure $ev --tonemap $t -o "$tmp/$t$ev.ppm"
		if out=$($PY - "$tmp/lin.pfm" "$tmp/$t$ev.ppm" $t $ev <<'PY'
import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm, read_ppm, srgb8
w, h, lin = read_pfm(sys.argv[1])
_, _, px = read_ppm(sys.argv[2])
curve, scale = sys.argv[3], 2.0 ** float(sys.argv[4])
def tone(v):
    v *= scale
    if not v > 0:
        return 0.0
    if curve == 'reinhard':      # Reinhard et al. 2002, eq. 3
        return v / (1 + v)
    if curve == 'aces':          # Narkowicz 2015
        return v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14)
    return v
bad = sum(1 for a, b in zip(lin, px) if abs(srgb8(tone(a)) - b) > 1)
print('%d of %d bytes off by more than one code' % (bad, len(px)))
sys.exit(1 if bad else 0)
PY
); then pass; else fail "--tonemap $t --exposure $ev: $out"; fi
	done
done
# a higher exposure with a curve keeps highlights below white where clip burns them
n_clip=$($PY -c "import sys; sys.path.insert(0, 'tests'); from imgcmp import read_ppm; print(sum(1 for v in read_ppm('$tmp/clip6.ppm')[2] if v == 255))")
n_rein=$($PY -c "import sys; sys.path.insert(0, 'tests'); from imgcmp import read_ppm; print(sum(1 for v in read_ppm('$tmp/reinhard6.ppm')[2] if v == 255))")
check "at +6 EV clip burns $n_clip bytes to 255, reinhard fewer ($n_rein)" [ "$n_rein" -lt "$n_clip" ]
# PNG takes the same bytes as the PPM
if $PY -c 'import zlib' 2>/dev/null; then
	g scenes/cornell.scn --size $sz --spp 4 --quiet --exposure 2 --tonemap aces -o "$tmp/aces2.png"
	if out=$($PY tests/png_decode.py "$tmp/aces2.png" "$tmp/aces2.ppm"); then pass; else fail "PNG with --tonemap: $out"; fi
else
	skip "python3 with zlib not found: PNG not decoded"
fi
for bad in "--exposure nan" "--exposure 100" "--exposure 1x" "--tonemap filmic"; do
	g scenes/cornell.scn --size 8x8 $bad -o "$tmp/bad.ppm" 2> "$tmp/err"
	rc=$?
	check "$bad: exit 2, one line ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && [ ! -e "$tmp/bad.ppm" ]'
done
done_tests
