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

# and the good case writes the file
$GLINT_EMU "$GLINT" "$tmp/ok.scn" -o "$tmp/out.ppm" 2> "$tmp/stderr"
check "good scene: exit 0" [ $? = 0 ]
check "good scene: image written" [ -s "$tmp/out.ppm" ]
check "good scene: PPM header" [ "$(head -c 2 "$tmp/out.ppm")" = P6 ]
check "--help exits 0" $GLINT_EMU "$GLINT" --help
check "--version names glint" sh -c "$GLINT_EMU $GLINT --version | grep -q '^glint '"
done_tests
