#!/bin/sh
# isa_copy.sh ISA OUT.o IN.o...: one ISA's copy of the SIMD code for the
# dispatching build (make SIMD=multi; simd/dispatch.h tells the design).
#
# The objects, compiled for ISA, are linked into one relocatable OUT.o in
# which every global symbol they define gets the suffix _ISA, at its
# definition and at every call to it from inside the copy (objcopy renames
# the symbol, so the sources stay as they are). What they call outside the
# SIMD code (libc, the arena, err) keeps its name. OUT's list of renamed
# names goes to OUT-without-.o.syms, from which the Makefile generates the
# jumps of simd/dispatch.c. A global that is not a function (data every
# copy would define once more) is an error: the SIMD code's state must be
# static or live outside it.
set -eu
isa=$1 out=$2
shift 2
: "${CC:=cc}" "${NM:=nm}" "${OBJCOPY:=objcopy}"
$CC -r -nostdlib -o "$out.whole" "$@"
$NM -g --defined-only "$out.whole" > "$out.nm"
bad=$(awk '$2 != "T" { print $3 " (" $2 ")" }' "$out.nm")
if [ -n "$bad" ]; then
	echo "isa_copy.sh: the SIMD code defines globals that are not functions, which each ISA's copy would" \
	     "define again: make them static or move them out of the files that include simd.h:" $bad >&2
	rm -f "$out.whole" "$out.nm"
	exit 1
fi
awk '{ print $3 }' "$out.nm" | LC_ALL=C sort > "${out%.o}.syms"
awk -v s="_$isa" '{ print $3, $3 s }' "$out.nm" > "$out.map"
$OBJCOPY --redefine-syms="$out.map" "$out.whole" "$out"
rm -f "$out.whole" "$out.nm" "$out.map"
