#!/usr/bin/env bash
# all.sh - `make test`: builds and tests every configuration this machine can.
#
#   native (SIMD from the target; and SIMD=sse when that is avx2 or avx512,
#   SIMD=avx2 when it is avx512), native
#   scalar, native ASan+UBSan, a clang
#   build, the libFuzzer targets' check (make fuzz-check), aarch64 NEON
#   under qemu-aarch64 (cortex-a53), armv7 NEON under qemu-arm (cortex-a7).
#   A configuration whose compiler or emulator is missing is skipped with
#   the reason. Ends with "N passed, N failed, N skipped".
set -u
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
export GLINT_SHARED=${GLINT_SHARED:-$(cd .. && pwd)/shared}
if [ ! -d "$GLINT_SHARED/meshes" ]; then
	echo "note: $GLINT_SHARED/meshes not found: tests that need the shared meshes will skip"
fi
mk() { make -s -j"$jobs" "$@"; }
have() { command -v "$1" >/dev/null 2>&1; }
total_p=0 total_f=0 total_s=0 status=0

config() { # label, make args..., then -- EMU words
	local label=$1; shift
	local margs=() emu=""
	while [ $# -gt 0 ] && [ "$1" != "--" ]; do margs+=("$1"); shift; done
	[ $# -gt 0 ] && shift && emu="$*"
	local build
	build=$(make -s "${margs[@]}" print-build) || { echo "FAIL $label: make print-build"; total_f=$((total_f + 1)); status=1; return; }
	echo "### $label ($build)"
	rm -f "$build/results.txt"
	if ! mk "${margs[@]}" tests; then
		echo "FAIL $label: build failed"; total_f=$((total_f + 1)); status=1; return
	fi
	tests/run.sh "$build" "$emu" || status=1
	if [ -f "$build/results.txt" ]; then
		read -r _ p f s < "$build/results.txt"
		total_p=$((total_p + p)); total_f=$((total_f + f)); total_s=$((total_s + s))
	fi
}

skip_config() { echo "### $1: skipped: $2"; total_s=$((total_s + 1)); }


W=${WERROR:-0}
config "native" WERROR=$W
config "native-scalar" WERROR=$W SIMD=scalar
native_simd=$(make -s print-build); native_simd=${native_simd##*-}
if [ "$native_simd" = avx512 ]; then
	config "native-avx2" WERROR=$W SIMD=avx2   # the default is avx512 here: AVX2 alone too
fi
if [ "$native_simd" = avx2 ] || [ "$native_simd" = avx512 ]; then
	config "native-sse" WERROR=$W SIMD=sse   # SSE4.1 alone too
fi
if echo 'int main(void){return 0;}' | ${CC:-gcc} -fsanitize=address,undefined -x c -o /tmp/glint-san-probe - 2>/dev/null; then
	config "native-asan-ubsan" WERROR=$W SAN=address,undefined
else
	skip_config "native-asan-ubsan" "compiler cannot link -fsanitize=address,undefined"
fi
if pkg-config --exists libpng 2>/dev/null; then
	config "native-libpng" WERROR=$W PNG=1
else
	skip_config "native-libpng" "libpng not found by pkg-config (apt-get install libpng-dev pkg-config)"
fi
if have clang; then
	echo "### clang build"
	if mk CC=clang WERROR=$W BUILD=build/clang tests; then total_p=$((total_p + 1)); echo "clang: builds clean"
	else echo "FAIL clang build"; total_f=$((total_f + 1)); status=1; fi
else
	skip_config "clang" "clang not installed"
fi
for t in "aarch64-linux-gnu qemu-aarch64 /usr/aarch64-linux-gnu cortex-a53" \
         "arm-linux-gnueabihf qemu-arm /usr/arm-linux-gnueabihf cortex-a7"; do
	set -- $t
	if ! have "$1-gcc"; then skip_config "$1" "$1-gcc not installed (apt-get install gcc-$1)"; continue; fi
	if ! have "$2"; then skip_config "$1" "$2 not installed (apt-get install qemu-user)"; continue; fi
	config "$1-neon" WERROR=$W CROSS_COMPILE="$1-" -- "$2" -L "$3" -cpu "$4"
	if [ "$1" = aarch64-linux-gnu ]; then
		config "$1-scalar" WERROR=$W CROSS_COMPILE="$1-" SIMD=scalar -- "$2" -L "$3" -cpu "$4"
	fi
done
# libFuzzer targets (tests/fuzz): every regression input and corpus file
# once, then a few seconds of fuzzing each (make fuzz-check)
if echo 'int LLVMFuzzerTestOneInput(const char *d, long n){(void)d;(void)n;return 0;}' |
	clang -fsanitize=fuzzer,address,undefined -x c -o /tmp/glint-fuzz-probe - 2>/dev/null; then
	echo "### fuzz (make fuzz-check)"
	mk fuzz-check WERROR=$W > build/fuzz-check.log 2>&1
	rc=$?
	grep -E '^(fuzz |FAIL)' build/fuzz-check.log
	line=$(grep -E '^fuzz: [0-9]+ passed, [0-9]+ failed$' build/fuzz-check.log | tail -n 1)
	if [ -n "$line" ]; then
		p=${line#fuzz: }; p=${p%% *}; f=${line#*passed, }; f=${f%% *}
		total_p=$((total_p + p)); total_f=$((total_f + f))
		[ "$rc" = 0 ] || { [ "$f" = 0 ] && total_f=$((total_f + 1)); status=1; }
	else
		echo "FAIL fuzz: no summary line"; tail -n 5 build/fuzz-check.log; total_f=$((total_f + 1)); status=1
	fi
else
	skip_config "fuzz" "clang cannot link -fsanitize=fuzzer (apt-get install clang libclang-rt-14-dev)"
fi
# glint on real kernels' framebuffers under qemu-system (make test-fb-vm), when
# the emulator is there (.ci/run installs it; the kernels are fetched with apt)
if [ "${GLINT_FB_VM:-auto}" != no ] && have qemu-system-x86_64; then
	echo "### fb-vm (make test-fb-vm)"
	make -s test-fb-vm > build/fbvm.log 2>&1
	rc=$?
	grep -E '^(FAIL|SKIP)' build/fbvm.log
	line=$(grep -E '^T passed=[0-9]+ failed=[0-9]+ skipped=[0-9]+$' build/fbvm.log | tail -n 1)
	if [ -n "$line" ]; then
		p=${line#T passed=}; p=${p%% *}; f=${line#*failed=}; f=${f%% *}; s=${line#*skipped=}
		echo "fb-vm: $p passed, $f failed, $s skipped"
		total_p=$((total_p + p)); total_f=$((total_f + f)); total_s=$((total_s + s))
		[ "$rc" = 0 ] || { [ "$f" = 0 ] && total_f=$((total_f + 1)); status=1; }
	else
		echo "FAIL fb-vm: no summary line"; tail -n 5 build/fbvm.log; total_f=$((total_f + 1)); status=1
	fi
else
	skip_config "fb-vm" "qemu-system-x86_64 not installed (apt-get install qemu-system-x86 qemu-system-arm)"
fi
echo
echo "$total_p passed, $total_f failed, $total_s skipped"
[ "$status" = 0 ] && [ "$total_f" = 0 ]
