#!/usr/bin/env bash
# all.sh - `make test`: builds and tests every configuration this machine can.
#
#   native (the default build: on x86-64 the dispatching one, also run in
#   part under qemu-x86_64 -cpu Nehalem and -cpu Haswell; NATIVE=1 in part;
#   SIMD=sse when the CPU has avx2 or avx512, SIMD=avx2 when it has avx512), native
#   scalar, native ASan+UBSan, a clang
#   build, the libFuzzer targets' check (make fuzz-check), aarch64 NEON
#   under qemu-aarch64 (cortex-a53), armv7 NEON under qemu-arm (cortex-a7),
#   armv7 scalar under qemu-arm on a Cortex-A9 without NEON, riscv64 scalar
#   under qemu-riscv64. A configuration whose compiler or emulator is
#   missing is skipped with the reason. Ends with "N passed, N failed, N
#   skipped".
#
# The configurations are independent (a build folder each), so CONFIG_JOBS
# of them (default 2 where there are 2 cores or more) build and test at
# once, sharing JOBS cores (default: all): each gets make -j and TEST_JOBS
# of JOBS / CONFIG_JOBS, so that no more than JOBS processes run. They start
# longest first (by the seconds the last run wrote to build/all/times);
# each one's output goes to build/all/LABEL.log and is printed whole, in the
# order below, as soon as its turn comes. CONFIGS runs only the ones it
# names, of: native native-scalar native-only dispatch-Nehalem dispatch-Haswell
# native-avx2 native-sse native-asan-ubsan
# native-libpng clang fuzz aarch64-linux-gnu-neon aarch64-linux-gnu-scalar
# arm-linux-gnueabihf-neon arm-linux-gnueabihf-scalar riscv64-linux-gnu-scalar
# fb-vm.
set -u
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
cjobs=${CONFIG_JOBS:-$([ "$jobs" -ge 2 ] && echo 2 || echo 1)}
per=$((jobs / cjobs)); [ "$per" -ge 1 ] || per=1
export GLINT_SHARED=${GLINT_SHARED:-$(cd .. && pwd)/shared}
if [ ! -d "$GLINT_SHARED/meshes" ]; then
	echo "note: $GLINT_SHARED/meshes not found: tests that need the shared meshes will skip"
fi
mk() { make -s -j"$per" "$@"; }
have() { command -v "$1" >/dev/null 2>&1; }
logs=build/all
mkdir -p "$logs"

# Each job prints its lines and ends by writing "passed failed skipped
# status" to the result file $res (status 1: something failed).
config() { # label, make args..., then -- EMU words
	local label=$1; shift
	local margs=() emu=""
	while [ $# -gt 0 ] && [ "$1" != "--" ]; do margs+=("$1"); shift; done
	[ $# -gt 0 ] && shift && emu="$*"
	local build p=0 f=0 s=0 status=0
	build=$(make -s "${margs[@]}" print-build) || { echo "FAIL $label: make print-build"; echo "0 1 0 1" > "$res"; return; }
	echo "### $label ($build)"
	rm -f "$build/results.txt"
	if ! mk "${margs[@]}" tests; then
		echo "FAIL $label: build failed"; echo "0 1 0 1" > "$res"; return
	fi
	TEST_JOBS=$per tests/run.sh "$build" "$emu" || status=1
	if [ -f "$build/results.txt" ]; then
		read -r _ p f s < "$build/results.txt"
	fi
	echo "$p $f $s $status" > "$res"
}

skip_config() { echo "### $1: skipped: $2"; echo "0 0 1 0" > "$res"; }

# A few of a configuration's tests, where the whole suite would repeat
# another job's: the test programs and scripts named, run from here as
# tests/run.sh runs them (under EMU when it is not empty).
subset_config() { # label, "make args", "EMU words", tests...
	local label=$1 margs=$2 emu=$3; shift 3
	local build t out rc line tp tf ts p=0 f=0 s=0 status=0 emulated=0
	[ -n "$emu" ] && emulated=1
	build=$(make -s $margs print-build) || { echo "FAIL $label: make print-build"; echo "0 1 0 1" > "$res"; return; }
	echo "### $label ($build${emu:+ under $emu}: $*)"
	if ! mk $margs tests; then
		echo "FAIL $label: build failed"; echo "0 1 0 1" > "$res"; return
	fi
	for t in "$@"; do
		case $t in
		test_*) out=$(GLINT_EMULATED=$emulated GLINT_SHARED=$GLINT_SHARED $emu "$build/tests/$t" 2>&1) ;;
		*) out=$(GLINT="$PWD/$build/glint" GLINT_BUILD="$PWD/$build" GLINT_EMU="$emu" GLINT_EMULATED=$emulated \
			bash "tests/$t" 2>&1) ;;
		esac
		rc=$?
		line=$(echo "$out" | grep -E '^T passed=[0-9]+ failed=[0-9]+ skipped=[0-9]+$' | tail -n 1)
		if [ -z "$line" ]; then
			echo "FAIL $label $t: no summary line (exit $rc)"; echo "$out" | tail -n 5; f=$((f + 1)); status=1; continue
		fi
		tp=${line#T passed=}; tp=${tp%% *}; tf=${line#*failed=}; tf=${tf%% *}; ts=${line#*skipped=}
		p=$((p + tp)); f=$((f + tf)); s=$((s + ts))
		echo "$out" | grep -E '^(FAIL|SKIP)' | sed "s/^/  $label $t: /"
		if [ "$tf" != 0 ] || [ "$rc" != 0 ]; then [ "$tf" = 0 ] && f=$((f + 1)); status=1; fi
	done
	echo "$label: $p passed, $f failed, $s skipped"
	echo "$p $f $s $status" > "$res"
}

clang_build() {
	echo "### clang build"
	if mk CC=clang WERROR=$W BUILD=build/clang tests; then echo "clang: builds clean"; echo "1 0 0 0" > "$res"
	else echo "FAIL clang build"; echo "0 1 0 1" > "$res"; fi
}

# libFuzzer targets (tests/fuzz): every regression input and corpus file
# once, then a few seconds of fuzzing each (make fuzz-check)
fuzz_check() {
	echo "### fuzz (make fuzz-check)"
	mk fuzz-check WERROR=$W > build/fuzz-check.log 2>&1
	local rc=$? p f line
	grep -E '^(fuzz |FAIL)' build/fuzz-check.log
	line=$(grep -E '^fuzz: [0-9]+ passed, [0-9]+ failed$' build/fuzz-check.log | tail -n 1)
	if [ -n "$line" ]; then
		p=${line#fuzz: }; p=${p%% *}; f=${line#*passed, }; f=${f%% *}
		if [ "$rc" = 0 ]; then echo "$p $f 0 0" > "$res"; else [ "$f" = 0 ] && f=1; echo "$p $f 0 1" > "$res"; fi
	else
		echo "FAIL fuzz: no summary line"; tail -n 5 build/fuzz-check.log; echo "0 1 0 1" > "$res"
	fi
}

# glint on real kernels' framebuffers under qemu-system (make test-fb-vm), when
# the emulator is there (.ci/run installs it; the kernels are fetched with apt)
fb_vm() {
	echo "### fb-vm (make test-fb-vm)"
	make -s test-fb-vm > build/fbvm.log 2>&1
	local rc=$? line p f s
	grep -E '^(FAIL|SKIP)' build/fbvm.log
	line=$(grep -E '^T passed=[0-9]+ failed=[0-9]+ skipped=[0-9]+$' build/fbvm.log | tail -n 1)
	if [ -n "$line" ]; then
		p=${line#T passed=}; p=${p%% *}; f=${line#*failed=}; f=${f%% *}; s=${line#*skipped=}
		echo "fb-vm: $p passed, $f failed, $s skipped"
		if [ "$rc" = 0 ]; then echo "$p $f $s 0" > "$res"
		else [ "$f" = 0 ] && f=1; echo "$p $f $s 1" > "$res"; fi
	else
		echo "FAIL fb-vm: no summary line"; tail -n 5 build/fbvm.log; echo "0 1 0 1" > "$res"
	fi
}

# The jobs, in the order they are printed: label, then the command.
labels=() cmds=()
job() {
	case " ${CONFIGS:-$1} " in *" $1 "*) ;; *) return ;; esac   # CONFIGS="native fb-vm": only those
	labels+=("$1"); shift; cmds+=("$(printf '%q ' "$@")")
}

W=${WERROR:-0}
job native config native WERROR=$W
job native-scalar config native-scalar WERROR=$W SIMD=scalar
native_simd=$(make -s NATIVE=1 print-build); native_simd=${native_simd##*-}
# x86-64: the default build dispatches (SIMD=multi); the native-only one
# (NATIVE=1) beside it, and the default one on CPUs without AVX-512 and
# without AVX (qemu-x86_64's Haswell and Nehalem models) picks their ISA
# and gives the same bits
if [ "$(make -s print-build)" != "$(make -s NATIVE=1 print-build)" ]; then
	job native-only subset_config native-only "WERROR=$W NATIVE=1" "" cli_dispatch.sh cli_render.sh test_accel_teapot
	for cpu in Nehalem Haswell; do
		if have qemu-x86_64; then
			job "dispatch-$cpu" subset_config "dispatch-$cpu" "WERROR=$W" "qemu-x86_64 -cpu $cpu" \
				cli_dispatch.sh cli_render.sh test_accel_teapot test_accel_wt
		else
			job "dispatch-$cpu" skip_config "dispatch-$cpu" "qemu-x86_64 not installed (apt-get install qemu-user)"
		fi
	done
fi
if [ "$native_simd" = avx512 ]; then
	job native-avx2 config native-avx2 WERROR=$W SIMD=avx2   # the default is avx512 here: AVX2 alone too
fi
if [ "$native_simd" = avx2 ] || [ "$native_simd" = avx512 ]; then
	job native-sse config native-sse WERROR=$W SIMD=sse   # SSE4.1 alone too
fi
if echo 'int main(void){return 0;}' | ${CC:-gcc} -fsanitize=address,undefined -x c -o /tmp/glint-san-probe - 2>/dev/null; then
	job native-asan-ubsan config native-asan-ubsan WERROR=$W SAN=address,undefined
else
	job native-asan-ubsan skip_config native-asan-ubsan "compiler cannot link -fsanitize=address,undefined"
fi
if pkg-config --exists libpng 2>/dev/null; then
	job native-libpng config native-libpng WERROR=$W PNG=1
else
	job native-libpng skip_config native-libpng "libpng not found by pkg-config (apt-get install libpng-dev pkg-config)"
fi
if have clang; then
	job clang clang_build
else
	job clang skip_config clang "clang not installed"
fi
if echo 'int LLVMFuzzerTestOneInput(const char *d, long n){(void)d;(void)n;return 0;}' |
	clang -fsanitize=fuzzer,address,undefined -x c -o /tmp/glint-fuzz-probe - 2>/dev/null; then
	job fuzz fuzz_check
else
	job fuzz skip_config fuzz "clang cannot link -fsanitize=fuzzer (apt-get install clang libclang-rt-14-dev)"
fi
for t in "aarch64-linux-gnu qemu-aarch64 /usr/aarch64-linux-gnu cortex-a53" \
         "arm-linux-gnueabihf qemu-arm /usr/arm-linux-gnueabihf cortex-a7"; do
	set -- $t
	if ! have "$1-gcc"; then job "$1" skip_config "$1" "$1-gcc not installed (apt-get install gcc-$1)"; continue; fi
	if ! have "$2"; then job "$1" skip_config "$1" "$2 not installed (apt-get install qemu-user)"; continue; fi
	job "$1-neon" config "$1-neon" WERROR=$W CROSS_COMPILE="$1-" -- "$2" -L "$3" -cpu "$4"
	if [ "$1" = aarch64-linux-gnu ]; then
		job "$1-scalar" config "$1-scalar" WERROR=$W CROSS_COMPILE="$1-" SIMD=scalar -- "$2" -L "$3" -cpu "$4"
	fi
done
# armv7 without NEON (VFPv3-D16 cores such as a Cortex-A9 without its NEON
# unit): the scalar build's suite on such a core, and no NEON in the binary
noneon_config() {
	config "$@"
	local build p f s st
	build=$(make -s WERROR=$W CROSS_COMPILE=arm-linux-gnueabihf- SIMD=scalar print-build)
	read -r p f s st < "$res"
	if readelf -A "$build/glint" | grep -q Tag_Advanced_SIMD_arch; then
		echo "FAIL armv7 scalar: the binary is tagged as using NEON"; f=$((f + 1)); st=1
	else
		p=$((p + 1))
	fi
	if arm-linux-gnueabihf-objdump -d "$build/glint" | grep -qE '\sv(ld|st)[1-4]\.|\sv[a-z]+\.[a-z0-9]+\s+q[0-9]+'; then
		echo "FAIL armv7 scalar: NEON instructions in the binary"; f=$((f + 1)); st=1
	else
		p=$((p + 1))
	fi
	echo "armv7 scalar: no NEON tag, no NEON instruction (readelf -A, objdump -d)"
	echo "$p $f $s $st" > "$res"
}
if have arm-linux-gnueabihf-gcc && have qemu-arm && have readelf; then
	job arm-linux-gnueabihf-scalar noneon_config arm-linux-gnueabihf-scalar WERROR=$W \
		CROSS_COMPILE=arm-linux-gnueabihf- SIMD=scalar -- qemu-arm -L /usr/arm-linux-gnueabihf -cpu cortex-a9,neon=off
else
	job arm-linux-gnueabihf-scalar skip_config arm-linux-gnueabihf-scalar "arm-linux-gnueabihf-gcc or qemu-arm not installed"
fi
# riscv64 (VisionFive 2, Milk-V): scalar
if have riscv64-linux-gnu-gcc && have qemu-riscv64; then
	job riscv64-linux-gnu-scalar config riscv64-linux-gnu-scalar WERROR=$W CROSS_COMPILE=riscv64-linux-gnu- \
		-- qemu-riscv64 -L /usr/riscv64-linux-gnu
else
	job riscv64-linux-gnu-scalar skip_config riscv64-linux-gnu-scalar \
		"riscv64-linux-gnu-gcc or qemu-riscv64 not installed (apt-get install gcc-riscv64-linux-gnu qemu-user)"
fi
if [ "${GLINT_FB_VM:-auto}" != no ] && have qemu-system-x86_64; then
	job fb-vm fb_vm
else
	job fb-vm skip_config fb-vm "qemu-system-x86_64 not installed (apt-get install qemu-system-x86 qemu-system-arm)"
fi
n=${#labels[@]}

# longest first, by the last run's seconds, else by a guess (the emulated
# ones and the sanitizers are the long ones)
guess() {
	case $1 in
	fb-vm | *asan*) echo 9000 ;;
	aarch64* | arm* | riscv*) echo 8000 ;;
	clang) echo 10 ;;
	fuzz) echo 60 ;;
	*) echo 100 ;;
	esac
}
declare -A last=()
if [ -f "$logs/times" ]; then
	while read -r lb sec; do last[$lb]=$sec; done < "$logs/times"
fi
order=$(for ((i = 0; i < n; i++)); do echo "${last[${labels[i]}]:-$(guess "${labels[i]}")} $i"; done |
	sort -k1,1nr -k2,2n | cut -d' ' -f2)

run_job() { # index: the job's lines to $logs/LABEL.log, its result and seconds to $logs/i.res
	local i=$1 start res=$logs/$1.res.part r
	start=$(date +%s)
	(eval "${cmds[i]}") > "$logs/${labels[i]}.log" 2>&1
	r=$(cat "$res" 2>/dev/null)
	if [ -z "$r" ]; then   # the job died before its result
		echo "FAIL ${labels[i]}: ended without a result" >> "$logs/${labels[i]}.log"; r="0 1 0 1"
	fi
	echo "$r $(( $(date +%s) - start ))" > "$res" && mv "$res" "$logs/$i.res"
}

total_p=0 total_f=0 total_s=0 status=0 next=0
: > "$logs/times.part"
print_ready() { # prints the finished jobs whose turn has come
	local p f s st sec
	while [ "$next" -lt "$n" ] && [ -f "$logs/$next.res" ]; do
		cat "$logs/${labels[next]}.log"
		read -r p f s st sec < "$logs/$next.res"
		total_p=$((total_p + p)); total_f=$((total_f + f)); total_s=$((total_s + s))
		[ "$st" = 0 ] || status=1
		echo "${labels[next]} $sec" >> "$logs/times.part"
		rm -f "$logs/$next.res"
		next=$((next + 1))
	done
}

rm -f "$logs"/*.res "$logs"/*.res.part
for i in $order; do
	while [ "$(jobs -rp | wc -l)" -ge "$cjobs" ]; do
		wait -n
		print_ready
	done
	run_job "$i" &
done
wait
print_ready
for ((; next < n; next++)); do   # only if a job was killed before it wrote its result
	cat "$logs/${labels[next]}.log"; echo "FAIL ${labels[next]}: no result"; total_f=$((total_f + 1)); status=1
done
for lb in "${!last[@]}"; do   # the times of the jobs not run this time stay
	grep -q "^$lb " "$logs/times.part" || echo "$lb ${last[$lb]}" >> "$logs/times.part"
done
mv "$logs/times.part" "$logs/times"
echo
echo "$total_p passed, $total_f failed, $total_s skipped"
[ "$status" = 0 ] && [ "$total_f" = 0 ]
