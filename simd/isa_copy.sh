#!/bin/sh
# isa_copy.sh ISA OUT.o IN.o...: one ISA's copy of the SIMD code for the
# dispatching build (make SIMD=multi; simd/dispatch.h tells the design).
#
# The objects, compiled for ISA, are linked into one relocatable OUT.o in
# which every global function they define is renamed NAME_ISA (objcopy, so
# the sources stay as they are). Each object is renamed before the link, by
# the list of what it defines itself: a call inside one source file goes
# straight to its own copy, a call from one source file to another keeps the
# plain name and so goes through dispatch.c's jump, as a single-ISA build
# links it (test_accel_stream.c, which compiles its own accel_block.c, gets
# its copy called). What the SIMD code calls outside itself (libc, the
# arena, err) keeps its name. The list of renamed names goes to
# OUT-without-.o.syms, from which the Makefile generates the jumps of
# simd/dispatch.c. A global that is not a function (data every copy would
# define once more) is an error: the SIMD code's state must be static or
# live outside it.
set -eu
isa=$1 out=$2
shift 2
: "${CC:=cc}" "${NM:=nm}" "${OBJCOPY:=objcopy}"
tmp=$out.parts
rm -rf "$tmp"
mkdir -p "$tmp"
: > "$tmp/all.nm"
k=0
for o in "$@"; do
	k=$((k + 1))
	$NM -g --defined-only "$o" > "$tmp/$k.nm"
	bad=$(awk '$2 != "T" { print $3 " (" $2 ")" }' "$tmp/$k.nm")
	if [ -n "$bad" ]; then
		echo "isa_copy.sh: $o defines globals that are not functions, which each ISA's copy would define" \
		     "again: make them static or move them out of the files that include simd.h:" $bad >&2
		rm -rf "$tmp"
		exit 1
	fi
	awk -v s="_$isa" '{ print $3, $3 s }' "$tmp/$k.nm" > "$tmp/$k.map"
	$OBJCOPY --redefine-syms="$tmp/$k.map" "$o" "$tmp/$k.o"
	cat "$tmp/$k.nm" >> "$tmp/all.nm"
done
awk '{ print $3 }' "$tmp/all.nm" | LC_ALL=C sort > "${out%.o}.syms"
dup=$(uniq -d "${out%.o}.syms")
if [ -n "$dup" ]; then
	echo "isa_copy.sh: defined in two of the SIMD code's files:" $dup >&2
	rm -rf "$tmp"
	exit 1
fi
k=0
set --
for o in "$tmp"/*.o; do set -- "$@" "$o"; done
$CC -r -nostdlib -o "$out" "$@"
rm -rf "$tmp"
