#!/usr/bin/env bash
# cli_size.sh - the build under test stays inside its size budget: the
# stripped binary of $GLINT_BUILD (stripped with its target's own strip, as
# `make install` does), and the sum of its loaded sections (the same bytes
# without alignment padding, readelf -S), are at most what
# tests/size-budget.txt records for that build folder (the sizes when they
# were recorded + 5 %: tests/size.py --record). A folder with no line (sanitizer, static, libpng or custom
# builds), or a missing strip for its target, skips with the reason. The
# budget file must parse as well.
set -u
. tests/lib.sh
budget_file=tests/size-budget.txt
build=${GLINT_BUILD:-$(dirname "$GLINT")}
label=$(basename "$build")

# every non-comment line: a folder name and two positive byte counts
bad=$(awk '{ sub(/#.*/, "") } NF && (NF != 3 || $2 !~ /^[0-9]+$/ || $3 !~ /^[0-9]+$/ || $2 == 0 || $3 == 0) \
	{ print FILENAME ":" NR }' "$budget_file")
check "$budget_file parses (bad lines: ${bad:-none})" [ -z "$bad" ]

# within BYTES BUDGET: true when the binary fits
within() { [ "$1" -le "$2" ]; }

read -r budget lbudget <<EOF
$(awk -v l="$label" '{ sub(/#.*/, "") } $1 == l { print $2, $3 }' "$budget_file")
EOF
if [ -z "${budget:-}" ]; then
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
	# readelf -SW: [Nr] Name Type Address Off Size ES Flg ...: allocated, not NOBITS
	loaded=0
	while read -r _ type _ _ size _ flags _; do
		case $flags in *A*) [ "$type" != NOBITS ] && loaded=$((loaded + 16#$size)) ;; esac
	done <<EOF
$(readelf -SW "$tmp/glint" | sed -n 's/^ *\[ *[0-9]*\]//p')
EOF
	case "$loaded" in '' | *[!0-9]*) loaded=0 ;; esac
	echo "# $label: $bytes bytes stripped (budget $budget), $loaded in loaded sections (budget $lbudget)"
	check "$label stripped is $bytes bytes, past its budget of $budget ($budget_file; if the growth is meant, record it with python3 tests/size.py --record and say why in the commit)" \
		within "$bytes" "$budget"
	check "readelf -S of the stripped $label lists its loaded sections" [ "$loaded" -gt 0 ]
	check "$label's loaded sections are $loaded bytes, past their budget of $lbudget ($budget_file)" within "$loaded" "$lbudget"
else
	fail "$strip_tool could not strip $GLINT: $(head -n 1 "$tmp/err")"
fi
done_tests
