#!/usr/bin/env bash
# run.sh BUILD_DIR [EMU] - runs one configuration's tests.
#
# Every $BUILD/tests/test_* program and every tests/cli_*.sh script runs; each
# ends with "T passed=N failed=N skipped=N". EMU (e.g. "qemu-aarch64 -L ...")
# prefixes every program, and GLINT_EMULATED=1 tells tests to size down.
# Prints "LABEL: N passed, N failed, N skipped" and appends the counts to
# $BUILD/results.txt. Exit status: 1 if anything failed.
#
# TEST_JOBS (default: the number of cores) tests run at once, each into a
# file of its own; they are started longest first (by the times the last
# run wrote into $BUILD/test.log) so that no long test starts last, and
# their outputs go to $BUILD/test.log and the tally in the order above
# (programs, then scripts, by name), as soon as each one's turn comes:
# the log and the summary read the same whatever the job count.
set -u
build=${1:?usage: run.sh BUILD_DIR [EMU]}
emu=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
export GLINT_SHARED=${GLINT_SHARED:-$here/../../shared}
export GLINT_EMU="$emu"
if [ -n "$emu" ]; then export GLINT_EMULATED=1; else export GLINT_EMULATED=0; fi
export GLINT="$(cd "$build" && pwd)/glint"
export GLINT_BUILD="$(cd "$build" && pwd)"
label=$(basename "$build")
jobs=${TEST_JOBS:-$(nproc 2>/dev/null || echo 1)}
case "$jobs" in '' | *[!0-9]* | 0) jobs=1 ;; esac
pass=0 fail=0 skip=0 bad=0
log="$build/test.log"

tally() { # name, output file, exit status
	local line p f s
	line=$(grep -E '^T passed=[0-9]+ failed=[0-9]+ skipped=[0-9]+$' "$2" | tail -n 1)
	if [ -z "$line" ]; then
		echo "FAIL $label $1: no summary line (exit $3)"; tail -n 5 "$2"; fail=$((fail + 1)); bad=1; return
	fi
	p=${line#T passed=}; p=${p%% *}
	f=${line#*failed=}; f=${f%% *}
	s=${line#*skipped=}
	pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + s))
	if [ "$f" != 0 ] || [ "$3" != 0 ]; then
		[ "$f" = 0 ] && fail=$((fail + 1))
		echo "FAIL $label $1 (exit $3):"; grep -E '^(FAIL|SKIP)' "$2" | head -n 20; bad=1
	else
		grep -E '^SKIP' "$2" | sed "s/^/  $label $1: /"
	fi
}

# the tests, in the order of the log and the tally
names=() paths=() kinds=()
for t in "$build"/tests/test_*; do
	[ -x "$t" ] || continue
	case "$t" in *.d) continue ;; esac
	names+=("$(basename "$t")"); paths+=("$t"); kinds+=(prog)
done
for t in "$here"/cli_*.sh; do
	[ -f "$t" ] || continue
	names+=("$(basename "$t")"); paths+=("$t"); kinds+=(script)
done
n=${#names[@]}

# the last run's seconds per test (a test it did not run counts as long)
declare -A last=()
if [ -f "$log" ]; then
	while read -r _ nm sec _; do
		last[$nm]=${sec#(}
	done < <(grep -E '^== [^ ]+ \([0-9]+ s\)$' "$log")
fi
order=$(for ((i = 0; i < n; i++)); do echo "${last[${names[i]}]:-999999} $i"; done | sort -k1,1nr -k2,2n | cut -d' ' -f2)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
: > "$log"

run_one() { # index: output to $work/i.out, then "exit seconds" to $work/i.rc
	local i=$1 start rc
	start=$(date +%s)
	if [ "${kinds[i]}" = prog ]; then
		(cd "$here/.." && $emu "${paths[i]}") > "$work/$i.out" 2>&1
	else
		(cd "$here/.." && bash "${paths[i]}") > "$work/$i.out" 2>&1
	fi
	rc=$?
	echo "$rc $(( $(date +%s) - start ))" > "$work/$i.rc.part" && mv "$work/$i.rc.part" "$work/$i.rc"
}

next=0
report_ready() { # logs and tallies the finished tests whose turn has come
	local rc sec
	while [ "$next" -lt "$n" ] && [ -f "$work/$next.rc" ]; do
		read -r rc sec < "$work/$next.rc"
		echo "== ${names[next]} ($sec s)" >> "$log"; cat "$work/$next.out" >> "$log"
		tally "${names[next]}" "$work/$next.out" "$rc"
		next=$((next + 1))
	done
}

for i in $order; do
	while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do
		wait -n
		report_ready
	done
	run_one "$i" &
done
wait
report_ready
echo "$label: $pass passed, $fail failed, $skip skipped"
echo "$label $pass $fail $skip" >> "$build/results.txt"
[ "$bad" = 0 ] && [ "$fail" = 0 ]
