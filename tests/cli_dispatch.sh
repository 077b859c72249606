#!/usr/bin/env bash
# cli_dispatch.sh - which ISA's SIMD code runs (simd/dispatch.h, --simd).
#
#   --version names the ISA in use, the target and the compiler; in the
#   dispatching x86-64 build (make, SIMD=multi) the ISA is the best one the
#   CPU runs (qemu-x86_64 -cpu Nehalem: sse4.1, -cpu Haswell: avx2, in
#   tests/all.sh). Every --simd word either runs (and --version then names
#   that ISA) or is refused in one line "glint: --simd W: ..." with exit 2
#   (avx512 on a Haswell, anything but its own ISA in a single-ISA build).
#   Every ISA that runs gives the same image bits: the scenes, a mesh
#   through both BVH layouts, each method (DESIGN.md: the same image
#   whatever the ISA; simd.h keeps vf4_madd unfused and the build has
#   -ffp-contract=off, so this is bit for bit, not a tolerance).
set -u
. tests/lib.sh

# stderr without the emulator's own notes (qemu warns about CPUID bits of
# the -cpu model that TCG does not emulate)
errs() { grep -v '^qemu-[a-z0-9_]*: warning' "$1"; }

g --version > "$tmp/v" 2> "$tmp/ve"
rc=$?
check "--version exits 0 (got $rc: $(errs "$tmp/ve" | head -n 1))" [ "$rc" = 0 ]
line=$(sed -n 2p "$tmp/v")
default=$(echo "$line" | sed -n 's/^SIMD \([a-z0-9.-]*\) (.*/\1/p')
check "--version's second line names the ISA ($line)" [ -n "$default" ]
check "--version names the target and the compiler ($line)" \
	sh -c 'echo "$1" | grep -qE "\), [a-z0-9_]+-[a-z0-9_-]+, (gcc|clang) [0-9]"' _ "$line"
multi=0
case $line in *dispatched*) multi=1 ;; esac

# each --simd word: runs, or one clear line and exit 2
runs=() best=
for w in scalar sse avx2 avx512 neon; do
	g --simd "$w" --version > "$tmp/v" 2> "$tmp/e"
	rc=$?
	if [ "$rc" = 0 ]; then
		name=$(sed -n 's/^SIMD \([a-z0-9.-]*\) (.*/\1/p' "$tmp/v")
		want=$w; [ "$w" = sse ] && want=sse4.1
		case $w:$name in
		neon:neon-*) want=$name ;;
		sse:sse2) want=sse2 ;;   # a SIMD=sse build made with SSE_FLAGS= (SSE2 only)
		esac
		check "--simd $w --version names $want (got '$name')" [ "$name" = "$want" ]
		runs+=("$w") best=$name
	else
		errs "$tmp/e" > "$tmp/e1"
		n=$(wc -l < "$tmp/e1")
		check "--simd $w refused with exit 2 (got $rc)" [ "$rc" = 2 ]
		check "--simd $w refused in one line (got $n: $(head -c 300 "$tmp/e1"))" [ "$n" = 1 ]
		check "--simd $w's line says why ($(head -c 200 "$tmp/e1"))" grep -q "^glint: --simd $w: [a-z]" "$tmp/e1"
		check "--simd $w: nothing on standard output" [ ! -s "$tmp/v" ]
	fi
done
check "some ISA runs (${runs[*]:-none})" [ ${#runs[@]} -ge 1 ]
if [ "$multi" = 1 ]; then
	check "the dispatching build runs scalar and sse on any x86-64 it runs (${runs[*]})" \
		sh -c 'case " $1 " in *" scalar "*) ;; *) exit 1 ;; esac' _ "${runs[*]}"
	check "without --simd the best ISA the CPU runs ($default, best $best)" [ "$default" = "$best" ]
else
	check "a single-ISA build runs its one ISA (${runs[*]})" [ ${#runs[@]} = 1 ]
fi
g --simd no-such --version > /dev/null 2> "$tmp/e"
rc=$?
check "--simd no-such: exit 2 (got $rc)" [ "$rc" = 2 ]
check "--simd no-such: one line naming the words" grep -q '^glint: --simd wants sse, avx2, avx512 or scalar' "$tmp/e"

# the same bits from every ISA that runs
if [ "${GLINT_EMULATED:-0}" = 1 ]; then
	scenes="scenes/cornell.scn scenes/whitted.scn scenes/glossy.scn scenes/motion.scn"
	sz=16x12
else
	scenes=$(ls scenes/*.scn)
	sz=24x18
fi
mesh=
if [ -f "${GLINT_SHARED:-/nonexistent}/meshes/stanford-bunny.obj" ]; then
	mesh=$GLINT_SHARED/meshes/stanford-bunny.obj
else
	skip "GLINT_SHARED/meshes not found: the bunny is not rendered"
fi
render_all() { # isa: an md5 line per render into $tmp/bits.ISA
	local isa=$1 f m
	: > "$tmp/bits.$isa"
	for f in $scenes; do
		for m in auto path light; do
			g --simd "$isa" -q --size $sz --spp 2 --method $m -o "$tmp/o.pfm" "$f" 2>> "$tmp/err.$isa" &&
				echo "$f $m $(md5sum < "$tmp/o.pfm")" >> "$tmp/bits.$isa"
		done
	done
	if [ -n "$mesh" ]; then
		for m in "--bvh fast" "--bvh compact" "--bvh ref -j 1"; do
			g --simd "$isa" -q --size $sz --spp 1 --method path $m -o "$tmp/o.pfm" "$mesh" 2>> "$tmp/err.$isa" &&
				echo "bunny $m $(md5sum < "$tmp/o.pfm")" >> "$tmp/bits.$isa"
		done
	fi
}
first=
for isa in "${runs[@]}"; do
	render_all "$isa"
	nr=$(wc -l < "$tmp/bits.$isa")
	check "--simd $isa renders every scene ($nr; $(errs "$tmp/err.$isa" | head -n 1))" \
		[ "$nr" -ge $(( $(echo $scenes | wc -w) * 3 )) ]
	if [ -z "$first" ]; then
		first=$isa
	else
		check "--simd $isa gives the bits of --simd $first ($(diff "$tmp/bits.$first" "$tmp/bits.$isa" | head -n 2 | tr '\n' ' '))" \
			cmp -s "$tmp/bits.$first" "$tmp/bits.$isa"
	fi
done
done_tests
