#!/usr/bin/env bash
# cli_size.sh - the build under test stays inside its size budget: the
# stripped binary of $GLINT_BUILD (stripped with its target's own strip, as
# `make install` does) is at most the bytes tests/size-budget.txt records for
# that build folder (the size when it was recorded + 5 %: tests/size.py
# --record). A folder with no line (sanitizer, static, libpng or custom
# builds), or a missing strip for its target, skips with the reason. The
# budget file must parse as well.
set -u
. tests/lib.sh
budget_file=tests/size-budget.txt
build=${GLINT_BUILD:-$(dirname "$GLINT")}
label=$(basename "$build")

# every non-comment line: a folder name and a positive byte count
bad=$(awk '{ sub(/#.*/, "") } NF && (NF != 2 || $2 !~ /^[0-9]+$/ || $2 == 0) { print FILENAME ":" NR }' "$budget_file")
check "$budget_file parses (bad lines: ${bad:-none})" [ -z "$bad" ]

# within BYTES BUDGET: true when the binary fits
within() { [ "$1" -le "$2" ]; }

budget=$(awk -v l="$label" '{ sub(/#.*/, "") } $1 == l { print $2 }' "$budget_file")
if [ -z "$budget" ]; then
	skip "no size budget recorded for $label in $budget_file (python3 tests/size.py --record for a new target)"
	done_tests; exit
fi
# the triplet is the folder name without its last word (-neon, -scalar, -avx512, ...)
triplet=${label%-*}
if [ "$triplet" = "$(gcc -dumpmachine 2>/dev/null)" ] && command -v strip > /dev/null; then
	strip_tool=strip
elif command -v "$triplet-strip" > /dev/null; then
	strip_tool=$triplet-strip
else
	skip "$triplet-strip not installed (binutils-$triplet): cannot measure $label stripped"
	done_tests; exit
fi
if "$strip_tool" -o "$tmp/glint" "$GLINT" 2> "$tmp/err"; then
	bytes=$(wc -c < "$tmp/glint" | tr -d ' ')
	echo "# $label: $bytes bytes stripped, budget $budget ($((bytes * 100 / budget))% of it)"
	check "$label stripped is $bytes bytes, past its budget of $budget ($budget_file; if the growth is meant, record it with python3 tests/size.py --record and say why in the commit)" \
		within "$bytes" "$budget"
else
	fail "$strip_tool could not strip $GLINT: $(head -n 1 "$tmp/err")"
fi
done_tests
