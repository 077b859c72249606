#!/usr/bin/env bash
# run.sh - runs the libFuzzer targets of tests/fuzz (make fuzz, make fuzz-check).
#
#   tests/fuzz/run.sh fuzz SECONDS BUILD TARGET...   fuzz each target SECONDS on its corpus
#   tests/fuzz/run.sh check SECONDS BUILD TARGET...  every regression input and corpus file
#                                                    once, then SECONDS of fuzzing each
#
# Corpora: tests/fuzz/corpus/TARGET (committed, read only here); new entries
# go to BUILD/corpus-new/TARGET, crashes to BUILD/crashes/TARGET/ (copy one to
# tests/fuzz/regress/TARGET/ once it is understood: it then runs in every
# check). Prints one line per target and step, then "fuzz: N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
mode=$1 secs=$2
# absolute paths: a target runs each input inside its own folder (fuzz.h),
# and a crash's artifact is written from there
build=$(cd "$3" && pwd) || exit 2
top=$(pwd)
shift 3
pass=0 fail=0
for t in "$@"; do
	bin=$build/fuzz_$t
	corpus=$top/tests/fuzz/corpus/$t
	regress=$top/tests/fuzz/regress/$t
	new=$build/corpus-new/$t
	# a check starts from the committed corpus alone, not from what long
	# runs added (loading thousands of entries would outlast its seconds)
	[ "$mode" = check ] && new=$build/corpus-check/$t && rm -rf "$new"
	crashes=$build/crashes/$t
	mkdir -p "$new" "$crashes"
	dict=(); [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="$top/tests/fuzz/$t.dict")
	log=$build/fuzz_$t.log
	if [ "$mode" = check ]; then
		# a list of files: each runs once, no fuzzing
		files=()
		for f in "$regress"/* "$corpus"/*; do [ -f "$f" ] && files+=("$f"); done
		if "$bin" -close_fd_mask=3 -timeout=20 "${files[@]}" > "$log" 2>&1; then
			echo "fuzz $t: ${#files[@]} regression and corpus inputs: ok"; pass=$((pass + 1))
		else
			echo "FAIL fuzz $t: a regression or corpus input fails (see $log)"; tail -n 30 "$log"
			fail=$((fail + 1)); continue
		fi
	fi
	# fuzz: new entries go to the first folder given, the scratch one
	"$bin" -close_fd_mask=3 -timeout=20 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
		-max_total_time="$secs" -artifact_prefix="$crashes/" "${dict[@]}" "$new" "$corpus" > "$log" 2>&1
	rc=$?
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
	if [ "$rc" = 0 ]; then
		echo "fuzz $t: ${execs:-?} executions in ${secs} s, no crash"; pass=$((pass + 1))
	else
		echo "FAIL fuzz $t: rc $rc after ${execs:-?} executions; input in $crashes (log $log)"
		grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" | head -n 5
		fail=$((fail + 1))
	fi
done
echo "fuzz: $pass passed, $fail failed"
[ "$fail" = 0 ]
