#!/usr/bin/env bash
# cli_cornell.sh - the Cornell box from the published measurements, end to
# end: path tracing and light tracing (two unbiased estimators that share no
# code path beyond the scene) agree on the mean radiance of the image; the
# biased methods fall short by what they leave out (distrib: interreflection).
set -u
. tests/lib.sh
# measured over seeds: the relative difference of the two means has a
# standard deviation of about 0.5% for the emulated 16x16 at 64 spp, and
# about half that for 32x32; tolerances of 2.5% and 2% are 5 sigma or more,
# and still far below distrib's 40% deficit
if [ "${GLINT_EMULATED:-0}" = 1 ]; then size=16x16 spp=64 tol=0.025; else size=32x32 spp=64 tol=0.02; fi
for m in path light distrib; do
	g scenes/cornell.scn --method $m --size $size --spp $spp --seed 11 --quiet -o "$tmp/$m.pfm" ||
		fail "cornell --method $m did not render"
done
while read -r line; do case "$line" in OK*) pass ;; *) fail "$line" ;; esac; done < <(python3 - "$tmp" "$tol" <<'PY'

import sys
sys.path.insert(0, 'tests')
from imgcmp import read_pfm
mean = {}
for m in ('path', 'light', 'distrib'):
    w, h, px = read_pfm(f'{sys.argv[1]}/{m}.pfm')
    # the lower 3/4 of the image: walls, blocks and floor, lit only by the
    # lamp's light (the lamp itself, 17 W/(sr m^2) on a few edge pixels,
    # would dominate the mean with its coverage noise)
    lower = px[3 * w * (h // 4):]
    mean[m] = sum(lower) / len(lower)
print(f'# means: {mean}', file=sys.stderr)
rel = lambda a, b: abs(mean[a] - mean[b]) / mean[b]
print('OK' if rel('light', 'path') < float(sys.argv[2]) else f'light {mean["light"]:.5f} and path {mean["path"]:.5f} disagree')
print('OK' if mean['distrib'] < 0.9 * mean['path'] else f'distrib {mean["distrib"]:.5f} should miss the interreflection')
PY
)
done_tests
