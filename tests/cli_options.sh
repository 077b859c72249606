#!/usr/bin/env bash
# cli_options.sh - GNU-style command lines (src/opt.c) for rendering and
# bench: --opt=value and --opt value, short options with attached values
# and bundled flags, -- ending the options, one message for an unknown
# option wherever it stands, and --help naming every option the parser
# takes (read from the option tables in src/main.c and src/bench.c and the
# shared one in src/cli.c).
set -u
. tests/lib.sh
r() { g scenes/cornell.scn --size 13x9 "$@"; }
r --spp 2 -j 1 -q -o "$tmp/a.ppm"
for form in "--spp=2 -j1 -q" "--spp 2 --threads=1 --quiet" "--spp=2 -qj1" "--spp 2 -qj 1"; do
	r $form -o "$tmp/b.ppm"
	check "'$form' is '--spp 2 -j 1 -q'" cmp -s "$tmp/a.ppm" "$tmp/b.ppm"
done
r --spp 2 -q -o"$tmp/c.ppm"
check "-oFILE" cmp -s "$tmp/a.ppm" "$tmp/c.ppm"
r --spp 2 -q --output="$tmp/d.ppm"
check "--output=FILE" cmp -s "$tmp/a.ppm" "$tmp/d.ppm"
# -- ends the options: a scene whose name starts with a dash
cp scenes/cornell.scn "$tmp/-dash.scn"
(cd "$tmp" && $GLINT_EMU "$GLINT" --size 13x9 --spp 2 -j 1 -q -o e.ppm -- -dash.scn)
check "-- then a scene named -dash.scn" cmp -s "$tmp/a.ppm" "$tmp/e.ppm"
# the same message for an unknown option wherever it stands
for at in first middle last; do
	case $at in
	first) g --bogus scenes/cornell.scn --size 8x8 -o "$tmp/x.ppm" 2> "$tmp/err" ;;
	middle) g scenes/cornell.scn --bogus --size 8x8 -o "$tmp/x.ppm" 2> "$tmp/err" ;;
	last) g scenes/cornell.scn --size 8x8 -o "$tmp/x.ppm" --bogus 2> "$tmp/err" ;;
	esac
	rc=$?
	check "--bogus $at: exit 2, 'unknown option: --bogus' ($(cat "$tmp/err"))" \
		eval '[ $rc = 2 ] && [ "$(cat "$tmp/err")" = "glint: unknown option: --bogus (see glint --help)" ]'
done
g scenes/cornell.scn --stats=yes -o "$tmp/x.ppm" 2> "$tmp/err"
rc=$?
check "a value given to a flag: exit 2 ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && grep -q "takes no value" "$tmp/err"'
g scenes/cornell.scn -qz 2> "$tmp/err"
rc=$?
check "an unknown short flag in a bundle: exit 2 ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && grep -q "unknown option: -z" "$tmp/err"'
check "no image after a usage error" [ ! -e "$tmp/x.ppm" ]
# --help names every option of the parser's table
g --help > "$tmp/help"
# help_missing HELP FILE TABLE: the spellings in FILE's option table TABLE
# and in src/cli.c's shared one that HELP does not name ("none": all named)
help_missing() {
	$PY - "$@" <<'PY'
import re, sys
help = open(sys.argv[1]).read()
def table(path, name):
    src = open(path).read()
    t = src[src.index('cli_opt %s[]' % name):]
    t = t[:t.index('};')]
    rows = re.findall(r'\{ "([^"]+)", (?:"([^"]+)"|NULL), \d+, \w+ \}', t)
    if not rows:
        sys.exit('no rows in %s %s' % (path, name))
    return [n for row in rows for n in row if n]
names = table(sys.argv[2], sys.argv[3]) + table('src/cli.c', 'cli_shared_opts')
print(' '.join(n for n in names if not re.search(r'(^|[\s,])%s([\s,=]|$)' % re.escape(n), help, re.M)) or 'none')
PY
}
missing=$(help_missing "$tmp/help" src/main.c render_opts)
check "glint --help lists every option (missing: $missing)" [ "$missing" = none ]
# the camera and sky from the command line are the scene's camera and env lines
sed 's/^camera.*/camera eye 278 273 -600 look 278 273 0 up 0 1 0 fov 50 aperture 5 focus 700/' scenes/cornell.scn > "$tmp/cam.scn"
g "$tmp/cam.scn" --size 13x9 --spp 2 -q -o "$tmp/cam1.ppm"
r --spp 2 -q --eye 278,273,-600 --look 278 273 0 --up=0,1,0 --fov 50 --aperture 5 --focus 700 -o "$tmp/cam2.ppm"
check "--eye/--look/--up/--fov/--aperture/--focus are the scene's camera line" cmp -s "$tmp/cam1.ppm" "$tmp/cam2.ppm"
printf 'env 0.25 0.5 1\n' >> "$tmp/cam.scn"
g "$tmp/cam.scn" --size 13x9 --spp 2 -q -o "$tmp/sky1.pfm"
g "$tmp/cam.scn" --size 13x9 --spp 2 -q --sky 0.25,0.5,1 -o "$tmp/sky2.pfm"
check "--sky is the scene's env line" cmp -s "$tmp/sky1.pfm" "$tmp/sky2.pfm"
for bad in "--eye 1,2" "--eye 0,0,0 --look 0,0,0" "--fov 180" "--sky -1,0,0" "--up 0,0,1 --eye 278,273,-600 --look 278,273,0"; do
	r $bad -o "$tmp/x.ppm" 2> "$tmp/err"
	rc=$?
	check "$bad: exit 2, one line ($(cat "$tmp/err"))" eval '[ $rc = 2 ] && [ "$(wc -l < "$tmp/err")" = 1 ] && [ ! -e "$tmp/x.ppm" ]'
done
# bench: the same forms, and --camera as 7 words or one word of commas
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$tmp/tri.obj"
g bench "$tmp/tri.obj" --size 8 --reps 1 --threads 1 --modes single --camera 0 0 3 0 0 0 40 > "$tmp/b1" 2>&1
g bench "$tmp/tri.obj" --size=8 --reps=1 -j1 --modes=single --camera=0,0,3,0,0,0,40 > "$tmp/b2" 2>&1
check "bench: --camera=a,b,... and -j1 give the same hits" \
	eval '[ -n "$(grep ^CHECK "$tmp/b1")" ] && [ "$(grep ^CHECK "$tmp/b1")" = "$(grep ^CHECK "$tmp/b2")" ]'
g bench --help > "$tmp/bhelp"
missing=$(help_missing "$tmp/bhelp" src/bench.c bench_opts)
check "glint bench --help lists every option (missing: $missing)" [ "$missing" = none ]
done_tests
