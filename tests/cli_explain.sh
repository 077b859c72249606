#!/usr/bin/env bash
# cli_explain.sh - glint --explain says what the render does: the sample
# dimensions it counts are the most the render's samples draw (--stats'
# "dimensions", taken from itg_ctx.dim after each sample, not from the
# explain code), its plan total is --stats' plan total, its method is the
# one the render reports; the lens and shutter dimensions are listed exactly
# when the camera has an aperture or a shutter; -n renders and writes
# nothing, and the explanation goes to stdout unless -o - takes it.
set -u
. tests/lib.sh
small="--size 32x24 --spp 4 -j 2 -q"
# under qemu: fewer methods and scenes (each run is a start-up and a render)
methods="auto path path-bsdf path-nee whitted distrib light"
scenes=$(ls scenes/*.scn)
if [ -n "${GLINT_EMULATED:-}" ]; then
	methods="auto path whitted distrib"
	scenes="scenes/cornell.scn scenes/dof.scn scenes/motion.scn"
fi
# ex ARGS: the explanation of a dry run; st ARGS: --stats of a render
ex() { g --explain -n $small "$@" 2> "$tmp/ex.err"; }
st() { g --stats $small -o none "$@" 2>&1 >/dev/null; }
field() { sed -n "$1" | head -n 1; }
# same A B: both given and equal; atmost A B: both given, A <= B
same() { [ -n "$1" ] && [ "$1" = "$2" ]; }
atmost() { [ -n "$1" ] && [ -n "$2" ] && [ "$1" -le "$2" ]; }

# dimensions: equal where a sample that reaches the depth cap draws them all
# (whitted; the path tracers at depth 3, where every path inside the closed
# Cornell box, and some in the open scenes, reaches it: roulette starts at
# the fourth vertex), a bound for distrib and light tracing
for case in "scenes/cornell.scn --depth 3" "scenes/dof.scn --depth 3" "scenes/motion.scn --depth 3" \
	"scenes/whitted.scn" "scenes/cornell.scn --aperture 5 --focus 800 --depth 2" \
	"scenes/cornell.scn --light-select all --light point 278,500,278,100 --depth 3"; do
	for m in $methods; do
		e=$(ex $case --method $m | field 's/^sample dimensions: \([0-9]*\) per sample\( at most\)\{0,1\} .*/\1\2/p')
		s=$(st $case --method $m | field 's/^dimensions: \([0-9]*\) drawn.*/\1/p')
		case $e in
		*" at most") check "$case --method $m: the render drew $s <= ${e% at most}" atmost "$s" "${e% at most}" ;;
		*) check "$case --method $m: explain counts $e dimensions, the render drew $s" same "$e" "$s" ;;
		esac
	done
done

# the plan total and the method, as the render reports them
for sc in $scenes; do
	for m in auto light; do
		ex "$sc" --method $m > "$tmp/ex"
		st "$sc" --method $m > "$tmp/st"
		e=$(field 's/^  total  *\([0-9.]*\) MiB.*/\1/p' < "$tmp/ex")
		s=$(field 's/^memory plan: .*: \([0-9.]*\) MiB; budget.*/\1/p' < "$tmp/st")
		check "$sc --method $m: plan total $e MiB in --explain, $s MiB in --stats" same "$e" "$s"
		e=$(field 's/^method: \([a-z-]*\) .*/\1/p' < "$tmp/ex")
		s=$(field 's/^render: \([a-z-]*\),.*/\1/p' < "$tmp/st")
		check "$sc --method $m: method '$e' in --explain, '$s' rendered" same "$e" "$s"
	done
done
# auto's reason names what decided it (a scene without a method line)
grep -v '^method' scenes/whitted.scn > "$tmp/pts.scn"
ex "$tmp/pts.scn" > "$tmp/ex"
check "whitted.scn without its method line: auto says point lights only" grep -q '^method: whitted (auto: point lights only' "$tmp/ex"
s=$(st "$tmp/pts.scn" | field 's/^render: \([a-z-]*\),.*/\1/p')
check "and renders with whitted ($s)" [ "$s" = whitted ]
rm -f "$tmp/pts.scn"
ex scenes/whitted.scn --method auto > "$tmp/ex"
check "--method auto leaves the scene's method line: said so" grep -q '^method: whitted (the scene.s method line)' "$tmp/ex"
ex scenes/glossy.scn > "$tmp/ex"
check "glossy.scn: auto names a light or a glossy material" grep -Eq '^method: path \(auto: (light [0-9]+ is|material .* is glossy)' "$tmp/ex"

# the lens and the shutter: listed when the camera has them, else said left out
ex scenes/dof.scn > "$tmp/dof"
ex scenes/motion.scn > "$tmp/motion"
ex scenes/cornell.scn > "$tmp/cornell"
check "dof.scn (aperture): the lens dimensions are listed" grep -q '^  2-3  *lens point' "$tmp/dof"
check "dof.scn: no 'lens: not drawn'" eval '! grep -q "lens: not drawn" "$tmp/dof"'
check "motion.scn (shutter): the time dimension is listed" grep -q '^  2  *shutter time' "$tmp/motion"
check "motion.scn (pinhole): 'lens: not drawn, the camera is a pinhole'" grep -q 'lens: not drawn, the camera is a pinhole' "$tmp/motion"
check "cornell.scn: neither lens nor time" eval 'grep -q "lens: not drawn" "$tmp/cornell" && grep -q "time: not drawn" "$tmp/cornell"'
check "a few dozen lines ($(wc -l < "$tmp/dof"))" [ "$(wc -l < "$tmp/dof")" -le 48 ]

# -n: nothing rendered or written, the explanation on stdout (stderr empty)
for f in x.ppm x.png x.pfm; do
	g --explain -n scenes/cornell.scn -o "$tmp/$f" > "$tmp/out" 2> "$tmp/err"
	rc=$?
	check "-n -o $f: exit 0, no file, nothing else in the folder" eval '[ $rc = 0 ] && [ ! -e "$tmp/$f" ] && [ -z "$(ls -A "$tmp" | grep -v "^out$\|^err$\|^ex\|^st$\|^dof$\|^motion$\|^cornell$")" ]'
	check "-n -o $f: the explanation on stdout, stderr empty ($(cat "$tmp/err"))" eval 'grep -q "^memory plan" "$tmp/out" && [ ! -s "$tmp/err" ]'
done
g -n scenes/cornell.scn -o "$tmp/y.ppm" > "$tmp/out" 2> "$tmp/err"
rc=$?
check "-n alone: exit 0, silent, no file" eval '[ $rc = 0 ] && [ ! -s "$tmp/out" ] && [ ! -s "$tmp/err" ] && [ ! -e "$tmp/y.ppm" ]'
g -n scenes/cornell.scn --mem 4K -o "$tmp/y.ppm" 2> "$tmp/err"
rc=$?
check "-n with a budget the scene does not fit: exit $rc, the reason ($(cat "$tmp/err"))" eval '[ $rc != 0 ] && grep -q "budget" "$tmp/err"'
# a render with --explain still renders; -o - keeps stdout for the image
g --explain $small scenes/cornell.scn -o "$tmp/z.ppm" > "$tmp/out"
check "--explain without -n renders and writes the image" eval '[ -s "$tmp/z.ppm" ] && grep -q "^method" "$tmp/out"'
g --explain $small scenes/cornell.scn -o - > "$tmp/img" 2> "$tmp/err"
check "--explain -o -: stdout is the image alone, the explanation on stderr" \
	eval 'cmp -s "$tmp/img" "$tmp/z.ppm" && grep -q "^memory plan" "$tmp/err"'
done_tests
