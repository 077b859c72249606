#!/usr/bin/env bash
# cli_png.sh - `-o x.png` end to end, with whichever PNG writer this build has
# (built-in deflate, or libpng with PNG=1): the file is decoded
# independently (tests/png_decode.py: python3's zlib, CRCs, all filters) and
# must equal the PPM of the same render pixel for pixel; written atomically.
set -u
. tests/lib.sh
if ! $PY -c 'import zlib' 2>/dev/null; then
	skip "python3 with zlib not found: PNG not decoded"
	done_tests; exit
fi
if [ "${GLINT_EMULATED:-0}" = 1 ]; then big=120x90; else big=320x240; fi
for size in 1x1 37x23 $big; do
	for scene in scenes/default.scn scenes/whitted.scn; do
		name=$(basename $scene .scn)-$size
		g $scene --size $size --spp 2 --quiet -o "$tmp/$name.png" &&
			g $scene --size $size --spp 2 --quiet -o "$tmp/$name.ppm"
		check "$name renders to .png and .ppm" [ -s "$tmp/$name.png" ] && [ -s "$tmp/$name.ppm" ]
		if out=$($PY tests/png_decode.py "$tmp/$name.png" "$tmp/$name.ppm"); then pass; else fail "$name: $out"; fi
	done
done
# real compression: the IDAT stream is within 15% of zlib's default level on
# the same filtered bytes (zlib is independent of glint's deflate), and a
# render compresses to well under its PPM
g scenes/cornell.scn --size 96x96 --spp 4 --quiet -o "$tmp/c.png" && g scenes/cornell.scn --size 96x96 --spp 4 --quiet -o "$tmp/c.ppm"
if out=$($PY - "$tmp/c.png" "$tmp/c.ppm" <<'PY'
import os, struct, sys, zlib
data = open(sys.argv[1], 'rb').read()
pos, idat = 8, b''
while pos < len(data):
    n, typ = struct.unpack('>I4s', data[pos:pos + 8])
    if typ == b'IDAT':
        idat += data[pos + 8:pos + 8 + n]
    pos += 12 + n
raw = zlib.decompress(idat)
ours, ref = len(idat), len(zlib.compress(raw, 6))
ppm = os.path.getsize(sys.argv[2])
print('deflate %d B, zlib -6 %d B (%.3fx), PPM %d B' % (ours, ref, ours / ref, ppm))
sys.exit(0 if ours <= 1.15 * ref and len(data) < 0.8 * ppm else 1)
PY
); then pass; else fail "PNG compression: $out"; fi
# the extension is case-insensitive, and the bytes do not depend on the name
g scenes/default.scn --size 37x23 --spp 2 --quiet -o "$tmp/UP.PNG"
check ".PNG works and equals .png" cmp -s "$tmp/UP.PNG" "$tmp/default-37x23.png"
# nothing but the outputs: no temporary left behind
check "no temporary files left" eval '[ -z "$(ls "$tmp" | grep -v -E "\.(png|ppm|PNG)$")" ]'
# an unwritable place fails before rendering, with the path, exit 2
g scenes/default.scn --size 8x8 --spp 1 --quiet -o "$tmp/nodir/x.png" 2> "$tmp/err"
rc=$?
check "missing directory: exit 2, one line naming it ($(cat "$tmp/err"))" \
	eval '[ $rc = 2 ] && grep -q "$tmp/nodir/x.png" "$tmp/err" && [ "$(wc -l < "$tmp/err")" = 1 ]'
check "missing directory: nothing written" [ ! -e "$tmp/nodir" ]
done_tests
