#!/usr/bin/env bash
# cli_exr.sh - `-o x.exr` end to end: every pixel type and compression, read
# back by an independent decoder (tests/exr_decode.py: python's zlib and
# struct and the OpenEXR layout) against the PFM of the same render, and by
# OpenImageIO's oiiotool when it is installed.
set -u
. tests/lib.sh
if [ "${GLINT_EMULATED:-0}" = 1 ]; then big=64x40; else big=160x123; fi
for size in 1x1 37x23 $big; do
	g scenes/cornell.scn --size $size --spp 2 --quiet -o "$tmp/ref.pfm"
	for px in float half; do
		for z in zip none; do
			name=$size-$px-$z
			g scenes/cornell.scn --size $size --spp 2 --quiet --exr $px --exr-compression $z -o "$tmp/$name.exr"
			check "$name renders to .exr" [ -s "$tmp/$name.exr" ]
			if out=$($PY tests/exr_decode.py "$tmp/$name.exr" "$tmp/ref.pfm"); then pass; else fail "$name: $out"; fi
		done
	done
	if command -v oiiotool >/dev/null 2>&1; then
		# float pixels are the PFM's exactly; OpenImageIO reads both
		for z in zip none; do
			out=$(oiiotool "$tmp/$size-float-$z.exr" "$tmp/ref.pfm" --fail 0 --diff 2>&1)
			check "$size float $z: oiiotool --diff against the PFM passes ($(echo "$out" | tail -n 1))" \
				eval 'echo "$out" | tail -n 1 | grep -q PASS'
		done
	else
		skip "oiiotool not installed (apt-get install openimageio-tools): EXR read by exr_decode.py only"
	fi
done
# ZIP pays on a render; the default is float ZIP
g scenes/cornell.scn --size $big --spp 2 --quiet -o "$tmp/default.exr"
check "the default EXR is float ZIP" cmp -s "$tmp/default.exr" "$tmp/$big-float-zip.exr"
zs=$(wc -c < "$tmp/$big-float-zip.exr"); ns=$(wc -c < "$tmp/$big-float-none.exr")
check "ZIP is smaller than none ($zs against $ns bytes)" [ "$zs" -lt "$ns" ]
# bad values are usage errors
g scenes/cornell.scn --size 8x8 --exr double -o "$tmp/x.exr" 2> "$tmp/err"
rc=$?
check "--exr double: exit 2, one line ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ]'
check "--exr double: nothing written" [ ! -e "$tmp/x.exr" ]
done_tests
