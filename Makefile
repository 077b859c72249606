# glint - build, run, test, bench, install.
#
#   make                                      native build (SIMD from the target)
#   make CROSS_COMPILE=aarch64-linux-gnu-     aarch64, NEON
#   make CROSS_COMPILE=arm-linux-gnueabihf-   armv7-a, NEON, hard float
#   make SIMD=scalar                          the portable path on any target
#   make SIMD=sse | SIMD=avx2 | SIMD=avx512   x86: SSE4.1 4-wide; the same with native 8-wide
#                                             vectors and FMA; that again for AVX-512 (F, VL, DQ,
#                                             BW: 32 vector registers, EVEX forms). The default is
#                                             the last of them this CPU runs
#   make SAN=address,undefined                sanitizer build
#   make PNG=1                                PNG through libpng (pkg-config)
#   make STATIC=1                             a static binary, one file for a board
#   make CROSS_COMPILE=riscv64-linux-gnu-     riscv64 (scalar: RVV is not used)
#   make run | test | check | bench | install (stripped) | uninstall PREFIX=/usr/local DESTDIR=
#   make fuzz FUZZ_SECONDS=N                  libFuzzer targets of tests/fuzz (clang), N s each
#   make fuzz-check                           CI: regression inputs, then 5 s of each target
#
# Each configuration builds into its own folder, build/<triplet>-<simd>[-san].

CROSS_COMPILE ?=
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
MACHINE := $(shell $(CC) -dumpmachine 2>/dev/null)
ifeq ($(MACHINE),)
$(error cannot run '$(CC)': install it or set CC / CROSS_COMPILE)
endif

ifneq ($(filter x86_64% i686% i386%,$(MACHINE)),)
# AVX2 (with FMA, which every AVX2 CPU has but the flag is separate), and
# AVX-512 beyond it, only for a native build on a CPU that has them: the
# binary runs here
cpu_has = $(shell grep -qw $(1) /proc/cpuinfo 2>/dev/null && echo y)
X86_AVX2 := $(and $(call cpu_has,avx2),$(call cpu_has,fma))
X86_AVX512 := $(and $(X86_AVX2),$(call cpu_has,avx512f),$(call cpu_has,avx512vl),$(call cpu_has,avx512dq),$(call cpu_has,avx512bw))
SIMD_DEFAULT := $(if $(CROSS_COMPILE),sse,$(if $(X86_AVX512),avx512,$(if $(X86_AVX2),avx2,sse)))
else ifneq ($(filter aarch64% arm%,$(MACHINE)),)
SIMD_DEFAULT := neon
else
SIMD_DEFAULT := scalar
endif
SIMD ?= $(SIMD_DEFAULT)
ifeq ($(filter $(SIMD),sse avx2 avx512 neon scalar),)
$(error SIMD must be sse, avx2, avx512, neon or scalar, not '$(SIMD)')
endif

ARCH_FLAGS :=
ifneq ($(filter arm%,$(MACHINE)),)
# NEON builds need the NEON unit; the scalar build is for any armv7-a core
# with the VFPv3-D16 floating point every hard-float board has (Cortex-A9
# without NEON, Tegra 2, many Marvell parts): no NEON instruction in it
ifeq ($(SIMD),neon)
ARCH_FLAGS += -march=armv7-a -mfpu=neon -mfloat-abi=hard
else
ARCH_FLAGS += -march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard
endif
endif
ifeq ($(SIMD),sse)
ifneq ($(filter x86_64% i686% i386%,$(MACHINE)),)
SSE_FLAGS ?= -msse4.1
ARCH_FLAGS += $(SSE_FLAGS)
endif
endif
ifeq ($(SIMD),avx2)
ARCH_FLAGS += -mavx2 -mfma
endif
ifeq ($(SIMD),avx512)
ARCH_FLAGS += -mavx2 -mfma -mavx512f -mavx512vl -mavx512dq -mavx512bw
endif

OPT ?= -O2
CFLAGS_BASE := -std=c11 $(OPT) -g -Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno
SIMD_DEF := $(if $(filter avx2 avx512,$(SIMD)),-DGLINT_SIMD_SSE=1 -DGLINT_SIMD_AVX2=1,-DGLINT_SIMD_$(shell echo $(SIMD) | tr a-z A-Z)=1)
SIMD_DEF += $(if $(filter avx512,$(SIMD)),-DGLINT_SIMD_AVX512=1)
CFLAGS ?=
CPPFLAGS ?=
LDFLAGS ?=
ifeq ($(WERROR),1)
CFLAGS_BASE += -Werror
endif

SUFFIX :=
ifneq ($(SAN),)
CFLAGS_BASE += -fsanitize=$(SAN) -fno-omit-frame-pointer -fno-sanitize-recover=all
LDFLAGS += -fsanitize=$(SAN)
SUFFIX := -san
endif

LDLIBS := -lm -lpthread
# STATIC=1: one self-contained file to copy to a board
ifeq ($(STATIC),1)
LDFLAGS += -static
SUFFIX := $(SUFFIX)-static
endif
ifeq ($(PNG),1)
CPPFLAGS += -DGLINT_LIBPNG=1 $(shell pkg-config --cflags libpng)
LDLIBS += $(shell pkg-config --libs libpng)
SUFFIX := $(SUFFIX)-png
endif

BUILD ?= build/$(MACHINE)-$(SIMD)$(SUFFIX)
ALL_CFLAGS := $(CFLAGS_BASE) $(ARCH_FLAGS) $(SIMD_DEF) $(CPPFLAGS) $(CFLAGS)

LIB_SRC := $(sort $(filter-out src/main.c,$(wildcard src/*.c)) $(wildcard platform/*.c) $(wildcard simd/*.c))
# One PNG writer per build: libpng with PNG=1, the built-in one otherwise.
ifeq ($(PNG),1)
LIB_SRC := $(filter-out platform/png_builtin.c,$(LIB_SRC))
else
LIB_SRC := $(filter-out platform/png_libpng.c,$(LIB_SRC))
endif
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
LIB := $(BUILD)/libglint.a
MAIN_OBJ := $(BUILD)/obj/src/main.o
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
DEPS := $(LIB_OBJ:.o=.d) $(MAIN_OBJ:.o=.d) $(TEST_BIN:=.d)

PREFIX ?= /usr/local
DESTDIR ?=
SHARED ?= $(abspath ../shared)
SCENE ?= scenes/default.scn
OUT ?= glint.ppm

# The build folder records the compiler and flags it was built with: a
# change of CC, CFLAGS, CPPFLAGS, LDFLAGS, OPT or WERROR rebuilds (SIMD,
# CROSS_COMPILE, SAN, PNG and STATIC choose the folder itself).
FLAGS_FILE := $(BUILD)/flags
FLAGS_NOW := $(CC) $(ALL_CFLAGS) $(LDFLAGS) $(LDLIBS)
FLAGS_OLD := $(shell cat $(FLAGS_FILE) 2>/dev/null)
ifneq ($(FLAGS_NOW),$(FLAGS_OLD))
ifneq ($(MAKECMDGOALS),print-build)
$(shell mkdir -p $(BUILD) && printf '%s\n' '$(subst ','"'"',$(FLAGS_NOW))' > $(FLAGS_FILE))
endif
endif

.PHONY: all run test check tests bench size chart install install-strip uninstall clean print-build glint
all: $(BUILD)/glint
# ./glint is the last native build made with `make` (a cross build's binary
# would only say "Exec format error" here)
ifeq ($(CROSS_COMPILE),)
all: glint
glint: $(BUILD)/glint
	@ln -sfn $(BUILD)/glint glint
endif

# glint.map beside it: the linker's map, which tests/size.py reads for what
# each object file puts in the binary
$(BUILD)/glint: $(MAIN_OBJ) $(LIB)
	$(CC) $(ALL_CFLAGS) $(LDFLAGS) -Wl,-Map=$@.map -o $@ $(filter %.o %.a,$^) $(LDLIBS)

$(LIB): $(LIB_OBJ)
	@rm -f $@
	$(CROSS_COMPILE)ar rcs $@ $^

# The packet kernels at -O3: 8-ray packets measured 1.1-1.35x faster than at
# -O2 with AVX2 and up to 1.16x with SSE (glint bench, bunny and
# sponza-interior), where the single-ray kernels measured up to 20% slower
# at -O3 and stay at OPT. The later -O wins on gcc's and clang's line.
$(BUILD)/obj/src/accel_packet.o $(BUILD)/obj/src/accel_anyhit.o $(BUILD)/obj/src/accel_stream.o $(BUILD)/obj/src/accel_block.o: ALL_CFLAGS += -O3

$(LIB_OBJ) $(MAIN_OBJ) $(TEST_BIN) $(BUILD)/glint: $(FLAGS_FILE)

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c -o $@ $<

$(BUILD)/tests/%: tests/%.c $(LIB) tests/t.h
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -MMD -MP -o $@ $< $(LIB) $(LDFLAGS) $(LDLIBS)

tests: $(BUILD)/glint $(TEST_BIN)

# LD_PRELOAD shims for the shell tests, built for the target (no sanitizer:
# they are preloaded ahead of the runtime): fbshim fakes /dev/fb0 for
# tests/cli_fb.sh, ioshim fails output writes midway for tests/cli_output.sh.
$(BUILD)/tests/%shim.so: tests/%shim.c
	@mkdir -p $(dir $@)
	$(CC) -std=c11 -O2 -Wall -Wextra -fPIC -shared $(ARCH_FLAGS) -o $@ $< -ldl
tests: $(BUILD)/tests/fbshim.so $(BUILD)/tests/ioshim.so

# Real-kernel framebuffer check under qemu-system (tests/fbvm/run.sh).
.PHONY: test-fb-vm
test-fb-vm:
	tests/fbvm/run.sh

print-build:
	@echo $(BUILD)

run: all
	./$(BUILD)/glint $(SCENE) -o $(OUT)
	@echo "glint: rendered $(SCENE) to $(abspath $(OUT))"

# check: this configuration's tests (EMU runs them under an emulator).
check: tests
	GLINT_SHARED=$(SHARED) tests/run.sh $(BUILD) "$(EMU)"

# test: every configuration this machine can build and run (README).
test:
	GLINT_SHARED=$(SHARED) tests/all.sh

bench: all
	GLINT_SHARED=$(SHARED) tests/bench.sh $(BUILD)/glint

# size: stripped bytes per target and per feature (tests/size.py; builds
# the targets it lists first: SIZE_TARGETS, default x86-64 aarch64 armv7
# riscv64, each skipped when its cross compiler is missing)
SIZE_TARGETS ?=
size:
	python3 tests/size.py $(SIZE_TARGETS)

# chart: error against time and samples for every method on the scene suite
# (glint chart; CHART=--quick for a first look): build/chart/index.md
chart: all
	$(BUILD)/glint chart $(CHART) -o $(BUILD)/chart

# install strips the binary (GNU's install-strip convention; its debug
# information is 6x the code): INSTALL_STRIP=0 keeps it. STRIP follows
# CROSS_COMPILE so a cross build strips with its own binutils.
STRIP ?= $(CROSS_COMPILE)strip
INSTALL_STRIP ?= 1
install: all
	install -d $(DESTDIR)$(PREFIX)/bin
	install -m 755 $(BUILD)/glint $(DESTDIR)$(PREFIX)/bin/glint
	$(if $(filter 1,$(INSTALL_STRIP)),$(STRIP) $(DESTDIR)$(PREFIX)/bin/glint)
	install -d $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man5
	install -m 644 src/glint.1 $(DESTDIR)$(PREFIX)/share/man/man1/glint.1
	install -m 644 src/glint.5 $(DESTDIR)$(PREFIX)/share/man/man5/glint.5
	install -d $(DESTDIR)$(PREFIX)/share/glint/scenes
	install -m 644 scenes/*.scn $(DESTDIR)$(PREFIX)/share/glint/scenes

install-strip: install

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/bin/glint $(DESTDIR)$(PREFIX)/share/man/man1/glint.1
	rm -f $(DESTDIR)$(PREFIX)/share/man/man5/glint.5
	rm -rf $(DESTDIR)$(PREFIX)/share/glint

# Fuzzing (tests/fuzz/README): libFuzzer targets built with clang, ASan and
# UBSan into build/fuzz (the library with -fsanitize=fuzzer-no-link). `fuzz`
# runs each target FUZZ_SECONDS on its committed corpus (new entries go to
# build/fuzz/corpus-new, crashes to build/fuzz/crashes); `fuzz-check` runs
# every regression input and corpus file once, then each target briefly.
FUZZ_CC ?= clang
FUZZ_BUILD := build/fuzz
FUZZ_SECONDS ?= 60
FUZZ_CHECK_SECONDS ?= 5
FUZZ_TARGETS := scene obj pfm rays cmdline
FUZZ_BIN := $(FUZZ_TARGETS:%=$(FUZZ_BUILD)/fuzz_%)
.PHONY: fuzz fuzz-check fuzz-build
$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h src/main.c $(FUZZ_BUILD)/libglint.a
	$(FUZZ_CC) -std=c11 -O2 -g -Wall -Wextra $(if $(filter 1,$(WERROR)),-Werror) $(ARCH_FLAGS) $(SIMD_DEF) \
		-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -MMD -MP \
		-DFUZZ_DATA='"$(abspath tests/data)"' -DFUZZ_FIXTURES='"$(abspath tests/fuzz/fixtures)"' \
		-o $@ $< $(FUZZ_BUILD)/libglint.a $(LDLIBS)
fuzz-build:
	@$(MAKE) -s CC=$(FUZZ_CC) SAN=fuzzer-no-link,address,undefined BUILD=$(FUZZ_BUILD) $(FUZZ_BUILD)/libglint.a
	@$(MAKE) -s $(FUZZ_BIN)
fuzz: fuzz-build
	tests/fuzz/run.sh fuzz $(FUZZ_SECONDS) $(FUZZ_BUILD) $(FUZZ_TARGETS)
fuzz-check: fuzz-build
	tests/fuzz/run.sh check $(FUZZ_CHECK_SECONDS) $(FUZZ_BUILD) $(FUZZ_TARGETS)
-include $(FUZZ_BIN:=.d)

clean:
	rm -rf build glint

-include $(DEPS)
