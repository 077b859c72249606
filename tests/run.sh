#!/usr/bin/env bash
# run.sh BUILD_DIR [EMU] - runs one configuration's tests.
#
# Every $BUILD/tests/test_* program and every tests/cli_*.sh script runs; each
# ends with "T passed=N failed=N skipped=N". EMU (e.g. "qemu-aarch64 -L ...")
# prefixes every program, and GLINT_EMULATED=1 tells tests to size down.
# Prints "LABEL: N passed, N failed, N skipped" and appends the counts to
# $BUILD/results.txt. Exit status: 1 if anything failed.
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
pass=0 fail=0 skip=0 bad=0
log="$build/test.log"
: > "$log"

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

out=$(mktemp)
for t in "$build"/tests/test_*; do
	[ -x "$t" ] || continue
	case "$t" in *.d) continue ;; esac
	name=$(basename "$t")
	start=$(date +%s)
	(cd "$here/.." && $emu "$t") > "$out" 2>&1
	rc=$?
	echo "== $name ($(( $(date +%s) - start )) s)" >> "$log"; cat "$out" >> "$log"
	tally "$name" "$out" "$rc"
done
for t in "$here"/cli_*.sh; do
	[ -f "$t" ] || continue
	name=$(basename "$t")
	start=$(date +%s)
	(cd "$here/.." && bash "$t") > "$out" 2>&1
	rc=$?
	echo "== $name ($(( $(date +%s) - start )) s)" >> "$log"; cat "$out" >> "$log"
	tally "$name" "$out" "$rc"
done
rm -f "$out"
echo "$label: $pass passed, $fail failed, $skip skipped"
echo "$label $pass $fail $skip" >> "$build/results.txt"
[ "$bad" = 0 ] && [ "$fail" = 0 ]
