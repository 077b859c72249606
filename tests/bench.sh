#!/usr/bin/env bash
# bench.sh GLINT - `make bench`: glint against Embree on BENCH.md's ray sets.
#
#   GLINT_SHARED=../shared tests/bench.sh build/x86_64-linux-gnu-sse/glint
#
# 1. Builds the Embree peer (tests/embree_peer.c against the build's
#    libglint.a and -lembree3) when Embree 3 is installed; it is a benchmark
#    peer only, never part of glint.
# 2. Runs `glint bench` and the peer on teapot, bunny, sponza (default view),
#    sponza-interior (--camera -9 2.5 0 9 4 0 60 --light 0 12 0) and rooms,
#    a large interior (332,270 triangles: sponza in a 5x1 row of rooms,
#    written at bench time by tests/rooms.sh into BENCH_OUT, the same view
#    from inside the middle room), one
#    after the other in this run, and prints a ratio table glint/Embree per
#    test (Mrays/s; > 1 means glint is faster), the BVH sizes and build times,
#    and the checksums of both against BENCH.md's published ones.
# 3. Callgrind instructions per ray (x86 only; valgrind does not run ARM
#    binaries here) of the build given (AVX2 or SSE; SIMD=avx2 for an AVX-512 one, which valgrind
#    cannot decode), SIMD=sse and SIMD=scalar on the teapot
#    (BENCH_ICOUNT_SIZE squared rays), per set and mode, from the inclusive cost of the per-set
#    worker functions bench_worker_primary/bounce/shadow.
#
# 4. Node tests, leaf visits and triangles per ray, per mesh, set and mode,
#    from a -DGLINT_TRAV_STATS=1 build of the same target (its STATS lines;
#    the counters are compiled out of glint itself).
#
# 5. The same per ray for x86_64 (SSE, scalar), aarch64 and armv7 (NEON,
#    scalar) from qemu-user's block logs (tests/qemu_icount.py; no plugin
#    needed), on static builds: one method for every ISA. It counts the accel
#    and bench functions only (no libc), in static non-PIE code, and lands
#    within a few percent of callgrind's inclusive count on x86.
#
# Knobs (environment): BENCH_SIZE (1024), BENCH_REPS (3), BENCH_THREADS
# (online CPUs), BENCH_MESHES (space-separated subset of: teapot bunny
# sponza interior rooms), BENCH_ROUNDS (2; each figure's best round is shown, which
# filters out the moments another process took the CPU), BENCH_CALLGRIND (1;
# 0 skips step 3), BENCH_STATS (1; 0 skips step 4), BENCH_QEMU_ICOUNT (1; 0 skips step 5), BENCH_ICOUNT_SIZE
# (64: the image side of steps 3 and 4, the same rays on every ISA), BENCH_OUT
# (folder for the raw logs, default the build folder). The machine is shared and
# noisy: compare the ratios, which are measured seconds apart, not absolutes.
set -u
glint=${1:?usage: bench.sh GLINT_BINARY}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=$(cd "$(dirname "$glint")" && pwd)
glint="$build/$(basename "$glint")"
shared=${GLINT_SHARED:-$root/../shared}
size=${BENCH_SIZE:-1024}
reps=${BENCH_REPS:-3}
threads=${BENCH_THREADS:-$(nproc 2>/dev/null || echo 2)}
meshes=${BENCH_MESHES:-teapot bunny sponza interior rooms}
isize=${BENCH_ICOUNT_SIZE:-64}
out=${BENCH_OUT:-$build}
mkdir -p "$out"
log="$out/bench.log"
: > "$log"

[ -x "$glint" ] || { echo "bench.sh: $glint not found (make first)"; exit 1; }
[ -d "$shared/meshes" ] || { echo "bench.sh: $shared/meshes not found (set GLINT_SHARED)"; exit 1; }

peer=""
if [ -f /usr/include/embree3/rtcore.h ] && [ -f "$build/libglint.a" ]; then
	peer="$build/embree_peer"
	cc=${CC:-cc}
	if ! $cc -std=gnu11 -O2 -I "$root/src" -o "$peer" "$here/embree_peer.c" "$build/libglint.a" \
		-lembree3 -lm -lpthread 2> "$out/embree_peer.build.log"; then
		echo "bench.sh: the Embree peer did not build (see $out/embree_peer.build.log); glint only"
		peer=""
	fi
else
	echo "bench.sh: Embree 3 not installed (apt-get install libembree-dev): glint only"
fi

# mesh_args NAME: the glint bench arguments of a mesh name in $args
mesh_args() {
	case $1 in
	teapot) args=("$shared/meshes/teapot.obj") ;;
	bunny) args=("$shared/meshes/stanford-bunny.obj") ;;
	sponza) args=("$shared/meshes/sponza.obj") ;;
	interior) args=("$shared/meshes/sponza.obj" --camera -9 2.5 0 9 4 0 60 --light 0 12 0 --view interior) ;;
	rooms)
		[ -s "$out/sponza-rooms5.obj" ] || bash "$here/rooms.sh" "$shared/meshes/sponza.obj" "$out/sponza-rooms5.obj" 5 ||
			return 1
		args=("$out/sponza-rooms5.obj" --camera -9 2.5 0 9 4 0 60 --light 0 12 0 --view interior) ;;
	*) return 1 ;;
	esac
}

rounds=${BENCH_ROUNDS:-2}
echo "bench: $(basename "$build"), ${size}x${size} rays, median of $reps runs, 1 and $threads threads," \
	"$rounds rounds (glint then Embree per mesh; the tables take each figure's best round)"
for round in $(seq 1 "$rounds"); do
for m in $meshes; do
	mesh_args "$m" || { echo "bench.sh: unknown mesh '$m'"; continue; }
	echo "== $m: glint" | tee -a "$log"
	"$glint" bench "${args[@]}" --size "$size" --reps "$reps" --threads "$threads" | tee -a "$log" | grep -E '^(BVH|CHECK)' | grep -v 'mode='
	if [ -n "$peer" ]; then
		echo "== $m: embree" | tee -a "$log"
		"$peer" "${args[@]}" --size "$size" --reps "$reps" --threads "$threads" | tee -a "$log" | grep -E '^(BVH|CHECK)' | grep -v 'mode='
	fi
done
done

# The tables, from the log. Keys are words key=value after the tag.
awk -v threads="$threads" -v size="$size" '
function kv(line, key,   i, n, w, a) {
	n = split(line, w, " ")
	for (i = 2; i <= n; i++) { split(w[i], a, "="); if (a[1] == key) return substr(w[i], length(key) + 2) }
	return ""
}
/^RESULT/ {
	tr = kv($0, "tracer"); if (tr == "") tr = "glint"
	v = kv($0, "view"); me = kv($0, "mesh"); sub(/\.obj$/, "", me); if (v != "default") me = me "-" v
	test = kv($0, "test"); split(test, p, "_"); set = p[1]; mode = p[2]; t = kv($0, "threads")
	x = kv($0, "mrays"); if (!((tr, me, set, mode, t) in r) || x + 0 > r[tr, me, set, mode, t] + 0) r[tr, me, set, mode, t] = x
	if (!((me, set) in seen)) { seen[me, set] = 1; order[++nk] = me SUBSEP set }
}
/^CHECK/ && !/mode=/ {
	tr = kv($0, "tracer"); if (tr == "") tr = "glint"
	v = kv($0, "view"); me = kv($0, "mesh"); sub(/\.obj$/, "", me); if (v != "default") me = me "-" v
	set = kv($0, "set"); h = kv($0, "hits"); if (h == "") h = kv($0, "occluded")
	ch[tr, me, set] = h; cs[tr, me, set] = kv($0, "sum_t")
}
/^BVH/ {
	tr = kv($0, "tracer"); if (tr == "") tr = "glint"
	me = kv($0, "mesh"); sub(/\.obj$/, "", me); ly = tr " " kv($0, "layout"); q = kv($0, "quality"); if (q != "") ly = ly "/" q
	if (!((me, ly) in bb)) { bo[me] = bo[me] SUBSEP ly; bb[me, ly] = kv($0, "bytes_per_tri"); bm[me, ly] = kv($0, "build_ms") }
	else if (kv($0, "build_ms") + 0 < bm[me, ly] + 0) bm[me, ly] = kv($0, "build_ms")
}
function best(tr, me, set, t, modes,   i, m, b, x) {
	b = 0; m = split(modes, x, " ")
	for (i = 1; i <= m; i++) if ((tr, me, set, x[i], t) in r && r[tr, me, set, x[i], t] + 0 > b) b = r[tr, me, set, x[i], t] + 0
	return b
}
function f(x) { return x == "" ? "-" : x }
BEGIN { gmodes = "single packet stream block"; emodes = "single packet coherent coherent16" }
function ratio(a, b) { return (a + 0 > 0 && b + 0 > 0) ? sprintf("%.2f", a / b) : "-" }
END {
	printf "\nMrays/s, 1 thread (ratio = glint / Embree; best = fastest mode of each)\n"
	printf "%-18s %-7s %7s %7s %7s %7s | %8s %8s %8s %8s | %6s %6s\n", "mesh", "set", "single", "packet", "stream", "block", "e.single", "e.pack8", "e.coh8", "e.coh16", "single", "best"
	for (i = 1; i <= nk; i++) {
		split(order[i], k, SUBSEP); me = k[1]; set = k[2]
		gs = r["glint", me, set, "single", 1]; ge = r["embree", me, set, "single", 1]
		printf "%-18s %-7s %7s %7s %7s %7s | %8s %8s %8s %8s | %6s %6s\n", me, set, f(gs), f(r["glint", me, set, "packet", 1]),
			f(r["glint", me, set, "stream", 1]), f(r["glint", me, set, "block", 1]), f(ge), f(r["embree", me, set, "packet", 1]),
			f(r["embree", me, set, "coherent", 1]), f(r["embree", me, set, "coherent16", 1]), ratio(gs, ge),
			ratio(best("glint", me, set, 1, gmodes), best("embree", me, set, 1, emodes))
	}
	if (threads > 1) {
		printf "\nMrays/s, %d threads, best mode of each\n", threads
		printf "%-18s %-7s %8s %8s %6s\n", "mesh", "set", "glint", "embree", "ratio"
		for (i = 1; i <= nk; i++) {
			split(order[i], k, SUBSEP); me = k[1]; set = k[2]
			g = best("glint", me, set, threads, gmodes); e = best("embree", me, set, threads, emodes)
			printf "%-18s %-7s %8.2f %8.2f %6s\n", me, set, g, e, ratio(g, e)
		}
	}
	printf "\nChecks (hits or occluded, sum of t) glint vs Embree, published in BENCH.md:\n"
	pub["stanford-bunny", "primary"] = "219815 76503.0682"
	pub["sponza-interior", "primary"] = "1043312 12731608.6"
	pub["sponza-interior", "bounce"] = "996811 7112639.74"
	pub["sponza-interior", "shadow"] = "446794"
	for (i = 1; i <= nk; i++) {
		split(order[i], k, SUBSEP); me = k[1]; set = k[2]
		rel = (cs["glint", me, set] != "" && cs["embree", me, set] + 0 != 0) ? sprintf("%.2g", (cs["glint", me, set] - cs["embree", me, set]) / cs["embree", me, set]) : "-"
		printf "%-18s %-7s glint %s %s | embree %s %s | rel sum diff %s%s\n", me, set, f(ch["glint", me, set]), f(cs["glint", me, set]),
			f(ch["embree", me, set]), f(cs["embree", me, set]), rel, (size == 1024 && (me, set) in pub) ? " | BENCH.md " pub[me, set] : ""
	}
	printf "\nBVH (bytes per triangle without the mesh; build ms on 1 thread, best round):\n"
	for (me in bo) {
		n = split(substr(bo[me], 2), ls, SUBSEP); line = ""
		for (i = 1; i <= n; i++) line = line sprintf(" %s %s B/tri %s ms;", ls[i], bb[me, ls[i]], bm[me, ls[i]])
		printf "%-16s%s\n", me, line
	}
}' "$log"

# Instructions per ray under callgrind (x86 only).
if [ "${BENCH_CALLGRIND:-1}" != 0 ] && command -v valgrind > /dev/null && command -v callgrind_annotate > /dev/null; then
	case $(basename "$build") in
	x86_64*|i686*)
		# the build given (its SIMD is the folder's last word: sse, avx2 or avx512),
		# and SIMD=sse and SIMD=scalar beside it; valgrind 3.19 does not
		# decode AVX-512, so an avx512 build is counted as SIMD=avx2 (the
		# same source, 16 vector registers and VEX forms)
		given=$(basename "$build" | sed 's/.*-//')
		bins="$given:$glint" extra="sse scalar"
		if [ "$given" = avx512 ]; then bins="" extra="avx2 sse scalar"; fi
		for simd in $extra; do
			case $bins in "$simd:"*) continue ;; esac
			other=$(cd "$root" && make -s SIMD=$simd print-build)
			if (cd "$root" && make -s -j2 SIMD=$simd all > "$out/$simd.build.log" 2>&1); then
				bins="$bins $simd:$root/$other/glint"
			else
				echo "bench.sh: the SIMD=$simd build failed (see $out/$simd.build.log)"
			fi
		done
		echo
		echo "Instructions per ray (callgrind, teapot ${isize}x$isize, 1 thread; inclusive cost of bench_worker_<set> / rays):"
		printf "%-7s %-7s %9s %9s %9s\n" build mode primary bounce shadow
		for b in $bins; do
			name=${b%%:*} bin=${b#*:}
			for mode in single packet stream block; do
				cg="$out/callgrind.$name.$mode.out"
				valgrind --tool=callgrind --callgrind-out-file="$cg" "$bin" bench "$shared/meshes/teapot.obj" \
					--size "$isize" --reps 1 --threads 1 --modes "$mode" > "$cg.txt" 2> /dev/null
				callgrind_annotate --inclusive=yes --threshold=100 "$cg" 2> /dev/null > "$cg.annot"
				line="$name $mode"
				for set in primary bounce shadow; do
					ir=$(grep -E "bench_worker_$set \[" "$cg.annot" | head -n 1 | awk '{ gsub(",", "", $1); print $1 }')
					rays=$(grep -E "^RESULT .*test=${set}_$mode " "$cg.txt" | head -n 1 | sed 's/.* rays=\([0-9]*\).*/\1/')
					if [ -n "$ir" ] && [ -n "$rays" ] && [ "$rays" -gt 0 ]; then
						line="$line $((ir / rays))"
					else
						line="$line -"
					fi
				done
				printf "%-7s %-7s %9s %9s %9s\n" $line
			done
		done
		;;
	*) echo "bench.sh: callgrind counts are x86 only (valgrind is not available for the ARM targets here)" ;;
	esac
fi
# Traversal counters per ray (what bounds each kernel): a stats build.
if [ "${BENCH_STATS:-1}" != 0 ]; then
	sb="$build-stats"
	if (cd "$root" && make -s -j2 BUILD="$sb" CFLAGS=-DGLINT_TRAV_STATS=1 "$sb/glint" > "$out/stats.build.log" 2>&1); then
		echo
		echo "Per ray (GLINT_TRAV_STATS build, ${size}x$size, fast layout): 4-wide node tests / leaf visits / triangles in those leaves"
		echo "(a row per scene: tris says its size, so the scaling from sponza-interior to rooms shows)"
		printf "%-16s %8s %-8s %-19s %-19s %-19s %-19s\n" mesh tris set single packet stream block
		for m in $meshes; do
			mesh_args "$m" || continue
			# triangles after fan triangulation, as glint numbers them
			tris=$(awk '$1 == "f" { n += NF - 3 } END { print n + 0 }' "${args[0]}")
			"$sb/glint" bench "${args[@]}" --size "$size" --reps 1 --threads 1 | grep '^STATS' | awk -v m="$m" -v tris="$tris" '
			{ for (i = 2; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
			  v[f["set"], f["mode"]] = sprintf("%.1f/%.2f/%.1f", f["nodes_per_ray"], f["leaves_per_ray"], f["tris_per_ray"]) }
			END { n = split("primary bounce shadow", sets, " ")
			      for (i = 1; i <= n; i++) printf "%-16s %8s %-8s %-19s %-19s %-19s %-19s\n", m, tris, sets[i],
				      v[sets[i], "single"], v[sets[i], "packet"], v[sets[i], "stream"], v[sets[i], "block"] }'
		done
	else
		echo "bench.sh: the GLINT_TRAV_STATS build failed (see $out/stats.build.log)"
	fi
fi
# ARM instructions per ray without valgrind or a TCG plugin: qemu-user's own
# logs of translated and executed blocks, filtered to glint's accel and bench
# functions (tests/qemu_icount.py), on static builds.
if [ "${BENCH_QEMU_ICOUNT:-1}" != 0 ] && command -v python3 > /dev/null; then
	printed=0
	for t in "x86_64 - qemu-x86_64 max sse" "aarch64 aarch64-linux-gnu- qemu-aarch64 cortex-a53 neon" \
		"armv7 arm-linux-gnueabihf- qemu-arm cortex-a7 neon"; do
		set -- $t
		label=$1 cross=${2#-} emu=$3 cpu=$4 vec=$5
		command -v "${cross}gcc" > /dev/null && command -v "$emu" > /dev/null || continue
		for simd in $vec scalar; do
			b="$out/icount-$label-$simd"
			if ! (cd "$root" && make -s -j2 CROSS_COMPILE="$cross" SIMD=$simd BUILD="$b" LDFLAGS=-static all \
				> "$b.build.log" 2>&1); then
				echo "bench.sh: static $label $simd build failed (see $b.build.log)"; continue
			fi
			for o in "$b"/obj/src/accel*.o "$b"/obj/src/bench.o; do
				"${cross}nm" --defined-only "$o" | awk '$2 ~ /^[tT]$/ { print $3 }'
			done | sort -u > "$b/names.txt"
			"${cross}nm" -S --defined-only "$b/glint" > "$b/nm.txt"
			ranges=$(python3 "$here/qemu_icount.py" ranges "$b/nm.txt" "$b/names.txt")
			if [ $printed = 0 ]; then
				echo
				echo "Instructions per ray (qemu-user exec log, teapot ${isize}x$isize, 1 thread; accel+bench code only):"
				printf "%-14s %-7s %9s %9s %9s\n" build mode primary bounce shadow
				printed=1
			fi
			for mode in single packet stream block; do
				$emu -cpu "$cpu" -d in_asm,exec,nochain -dfilter "$ranges" -D "$b/q.log" "$b/glint" bench \
					"$shared/meshes/teapot.obj" --size "$isize" --reps 1 --threads 1 --modes $mode > "$b/q.$mode.txt" 2>&1
				counts=$(python3 "$here/qemu_icount.py" "$b/q.log" "$b/q.$mode.txt" | awk '{ print $2 }')
				rm -f "$b/q.log"
				printf "%-14s %-7s %9s %9s %9s\n" "$label-$simd" $mode $counts
			done
		done
	done
fi
echo "raw lines: $log"
