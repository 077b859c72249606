#!/usr/bin/env bash
# cli_errors.sh - bad input gets one clear line, exit 2, and no output file.
set -u
. tests/lib.sh


# expect_fail NAME EXIT PATTERN ARGS...: exit status, a one-line message matching PATTERN, no output
expect_fail() {
	local name=$1 want=$2 pat=$3; shift 3
	rm -f "$tmp/out.ppm"
	$GLINT_EMU "$GLINT" "$@" > "$tmp/stdout" 2> "$tmp/stderr"
	local rc=$?
	check "$name: exit $want (got $rc)" [ "$rc" = "$want" ]
	check "$name: one line on stderr" [ "$(wc -l < "$tmp/stderr")" = 1 ]
	if ! grep -qE -- "$pat" "$tmp/stderr"; then
		fail "$name: message '$(cat "$tmp/stderr")' does not match '$pat'"
	else
		pass
	fi
	check "$name: no output file" [ ! -e "$tmp/out.ppm" ]
	check "$name: no temporary left" [ -z "$(ls -A "$tmp" | grep -E '\.glint-|\.tmp\.')" ]
}

printf 'image 8 8\nsphre 0 0 0 1 red\n' > "$tmp/bad_directive.scn"
printf 'image 8 8\nmaterial red diffuse 1 0 0\nsphere 0 0 abc 1 red\n' > "$tmp/bad_number.scn"
printf 'image 8 8\nsphere 0 0 0 1 nosuch\n' > "$tmp/bad_mat.scn"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n' > "$tmp/bad_index.obj"
printf 'image 8 8\nmethod fancy\n' > "$tmp/bad_method.scn"
printf 'image 8 8\nmaterial w diffuse 1 1 1\nsphere 0 0 0 1 w\nlight point 0 3 0 100\n' > "$tmp/ok.scn"

expect_fail "a directory as scene" 2 "scenes: cannot open: is a directory" scenes -o "$tmp/out.ppm"
expect_fail "missing scene" 2 "nosuch\.scn: cannot open" "$tmp/nosuch.scn" -o "$tmp/out.ppm"
expect_fail "bad directive" 2 "bad_directive\.scn:2: .*sphre" "$tmp/bad_directive.scn" -o "$tmp/out.ppm"
expect_fail "bad number" 2 "bad_number\.scn:3: .*abc" "$tmp/bad_number.scn" -o "$tmp/out.ppm"
expect_fail "unknown material" 2 "bad_mat\.scn:2: .*nosuch" "$tmp/bad_mat.scn" -o "$tmp/out.ppm"
expect_fail "obj index out of range" 2 "bad_index\.obj:4: " "$tmp/bad_index.obj" -o "$tmp/out.ppm"
expect_fail "unknown method in a scene" 2 "bad_method\.scn:2: unknown method 'fancy'" "$tmp/bad_method.scn" -o "$tmp/out.ppm"
expect_fail "bad flag" 2 "unknown option: --frobnicate" --frobnicate "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "bad --spp" 2 "--spp" --spp zero "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "bad --size" 2 "--size" --size 10by10 "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "bad --method" 2 "unknown --method" --method magic "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "bad --bvh-quality" 2 "--bvh-quality wants high or medium, got: best" --bvh-quality best "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "no scene" 2 "no scene given" -o "$tmp/out.ppm"
expect_fail "too small --mem" 2 "needs [0-9.]+ MiB, budget is 0\.0 MiB" --mem 1K "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "unwritable output" 2 "nodir/out\.ppm: cannot write" "$tmp/ok.scn" -o "$tmp/nodir/out.ppm"
expect_fail "unknown format" 2 "unsupported output format" "$tmp/ok.scn" -o "$tmp/out.gif"
# a part is a PFM, so its name must end in .pfm (not merely contain it)
expect_fail "--tile part named .pfm.ppm" 2 "a part \(--tile/--region\) is written as \.pfm, not: .*p\.pfm\.ppm" \
	--tile 1/2 "$tmp/ok.scn" -o "$tmp/p.pfm.ppm"
check "--tile part named .pfm.ppm: nothing written" [ ! -e "$tmp/p.pfm.ppm" ]
expect_fail "--region part named .PFM.png" 2 "a part \(--tile/--region\) is written as \.pfm" \
	--region 0,0,4,4 "$tmp/ok.scn" -o "$tmp/p.PFM.png"
mkdir "$tmp/dir.ppm"
expect_fail "output is a directory" 2 "dir\.ppm: cannot write: is a directory" "$tmp/ok.scn" -o "$tmp/dir.ppm"
mkfifo "$tmp/fifo.ppm"
expect_fail "output is a pipe" 2 "fifo\.ppm: cannot write: not a regular file" "$tmp/ok.scn" -o "$tmp/fifo.ppm"
check "output is a pipe: it stays a pipe" [ -p "$tmp/fifo.ppm" ]

# input that rendered a black image with exit 0, hung, or reached the terminal
d=tests/data
expect_fail "3000 random bytes as .obj" 2 "noise\.obj:[0-9]+: control byte 0x[0-9a-f]{2} \(not a text file\)$" $d/noise.obj -o "$tmp/out.ppm"
expect_fail "an empty .obj" 2 "empty\.obj: no faces" $d/empty.obj -o "$tmp/out.ppm"
expect_fail "an empty .scn" 2 "empty\.scn: nothing to render: no geometry" $d/empty.scn -o "$tmp/out.ppm"
expect_fail "an OBJ without faces" 2 "bad_noface\.obj: no faces" $d/bad_noface.obj -o "$tmp/out.ppm"
expect_fail "a text that is not OBJ" 2 "bad_notobj\.obj:1: not an OBJ file: 3 of its 4 statements" $d/bad_notobj.obj -o "$tmp/out.ppm"
expect_fail "geometry, nothing emits" 2 "bad_nolight\.scn: no light" $d/bad_nolight.scn -o "$tmp/out.ppm"
expect_fail "a light, no geometry" 2 "bad_nogeom\.scn: nothing to render" $d/bad_nogeom.scn -o "$tmp/out.ppm"
expect_fail "a NUL that hid a directive past the line limit" 2 "bad_nul\.scn:2: NUL byte$" $d/bad_nul.scn -o "$tmp/out.ppm"
expect_fail "a NUL in an OBJ line" 2 "bad_nul\.obj:2: NUL byte$" $d/bad_nul.obj -o "$tmp/out.ppm"
expect_fail "an ESC sequence in a directive" 2 "bad_ctrl\.scn:2: control byte 0x1b" $d/bad_ctrl.scn -o "$tmp/out.ppm"
expect_fail "eye and look 1e-30 apart" 2 "bad_cam_close\.scn:4: camera eye and look are too close" $d/bad_cam_close.scn -o "$tmp/out.ppm"
expect_fail "up (0, 1e-30, 1e-30)" 2 "bad_cam_up\.scn:4: camera up is too short" $d/bad_cam_up.scn -o "$tmp/out.ppm"
expect_fail "an eye at 3e38" 2 "bad_cam_far\.scn:4: camera eye 3e\+38 is beyond the coordinate limit of \+-1e9" $d/bad_cam_far.scn -o "$tmp/out.ppm"
expect_fail "a triangle at 1e30" 2 "bad_far\.scn:3: triangle vertex 1e\+30 is beyond" $d/bad_far.scn -o "$tmp/out.ppm"
expect_fail "a mesh scaled beyond the limit" 2 "tri\.obj:1: vertex coordinate \(after the transform of .*bad_scale\.scn:2\)" $d/bad_scale.scn -o "$tmp/out.ppm"
expect_fail "--mem nan" 2 "--mem wants a size such as 64M, got: nan" --mem nan "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "--mem inf" 2 "--mem wants a size" --mem inf "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "--mem hex" 2 "--mem wants a size" --mem 0x40M "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "--time inf" 2 "--time wants seconds" --time inf "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "--adaptive nan" 2 "--adaptive wants a threshold" --adaptive nan "$tmp/ok.scn" -o "$tmp/out.ppm"
expect_fail "bench --camera nan" 2 "not a number: nan" bench $d/tri.obj --camera nan 0 5 0 0 0 40
expect_fail "bench --camera 1e300" 2 "a coordinate beyond \+-1e9: 1e300" bench $d/tri.obj --camera 1e300 0 5 0 0 0 40
expect_fail "bench --camera 15 digits e300" 2 "not a number" bench $d/tri.obj --camera 999999999999999e300 0 5 0 0 0 40

# endless and huge inputs end with an error, fast
printf 'material w diffuse 1 1 1\nmesh /dev/zero mat w\n' > "$tmp/zero.scn"
for z in /dev/zero "$tmp/zero.scn"; do
	timeout 20 $GLINT_EMU "$GLINT" "$z" -o "$tmp/out.ppm" > /dev/null 2> "$tmp/stderr"
	rc=$?
	check "$z: exit 2 at once (got $rc)" [ "$rc" = 2 ]
	check "$z: NUL byte at line 1" grep -qx "/dev/zero:1: NUL byte" "$tmp/stderr"
done
if truncate -s 1073741825 "$tmp/big.scn" 2> /dev/null; then
	expect_fail "a regular file of 1 GiB + 1" 2 "big\.scn: cannot open: larger than 1 GiB$" "$tmp/big.scn" -o "$tmp/out.ppm"
	rm -f "$tmp/big.scn"
else
	skip "no sparse file for the 1 GiB limit"
fi
if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	skip "an endless pipe (1 GiB through the emulator)"
else
	yes '# a comment' | timeout 60 "$GLINT" /dev/stdin -o "$tmp/out.ppm" > /dev/null 2> "$tmp/stderr"
	rc=${PIPESTATUS[1]}
	check "an endless pipe: exit 2 (got $rc)" [ "$rc" = 2 ]
	check "an endless pipe: stops at the limit" grep -qE "^/dev/stdin:[0-9]+: file larger than 1 GiB$" "$tmp/stderr"
fi

# control bytes in a message are escaped: from a flag, a file name, UTF-8 kept
esc=$(printf '\033')
expect_fail "an ESC sequence in a flag" 2 'unknown --method: \\x1b\[31mred' --method "${esc}[31mred" "$tmp/ok.scn" -o "$tmp/out.ppm"
check "no ESC reaches the terminal" [ -z "$(tr -cd '\033' < "$tmp/stderr")" ]
expect_fail "control bytes and a C1 CSI in a file name" 2 'café\\x07\\xc2\\x9b\\xff\.scn: cannot open' "$tmp/café$(printf '\007\302\233\377').scn" -o "$tmp/out.ppm"
check "no BEL, CSI or stray byte reaches the terminal" [ -z "$(LC_ALL=C tr -d '\040-\176\303\251\n' < "$tmp/stderr")" ]

# an env and no geometry renders, with a one-line warning
$GLINT_EMU "$GLINT" $d/envonly.scn -o "$tmp/out.ppm" > /dev/null 2> "$tmp/stderr"
check "env, no geometry: exit 0" [ $? = 0 ]
check "env, no geometry: one line on stderr" [ "$(wc -l < "$tmp/stderr")" = 1 ]
check "env, no geometry: a warning" grep -q "envonly\.scn: warning: no geometry" "$tmp/stderr"
check "env, no geometry: image written" [ -s "$tmp/out.ppm" ]

# and the good case writes the file
$GLINT_EMU "$GLINT" "$tmp/ok.scn" -o "$tmp/out.ppm" 2> "$tmp/stderr"
check "good scene: exit 0" [ $? = 0 ]
check "good scene: image written" [ -s "$tmp/out.ppm" ]
check "good scene: PPM header" [ "$(head -c 2 "$tmp/out.ppm")" = P6 ]
check "--help exits 0" $GLINT_EMU "$GLINT" --help
check "--version names glint" sh -c "$GLINT_EMU $GLINT --version | grep -q '^glint '"
# a missing MTL is one warning line naming the OBJ's mtllib line; the model renders grey
g tests/data/nomtl.obj --size 8x8 --spp 1 -q -o "$tmp/nomtl.ppm" 2> "$tmp/err"
rc=$?
check "missing MTL: exit 0, one warning naming nomtl.obj:1 and not_there.mtl ($(cat "$tmp/err"))" \
	eval '[ $rc = 0 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && grep -q "^tests/data/nomtl.obj:1: warning: .*not_there.mtl.*using grey" "$tmp/err" && [ -s "$tmp/nomtl.ppm" ]'
done_tests
