# glint - build, run, test, bench, install.
#
#   make                                      native build; on x86-64 the dispatching one
#                                             (SIMD=multi): one binary for any x86-64, its SIMD
#                                             code compiled for scalar, SSE4.1, AVX2 and AVX-512
#                                             and picked at start-up from CPUID (--simd forces one)
#   make NATIVE=1 (or SIMD=native)            x86: only the best ISA this CPU runs (the build
#                                             before dispatch: it stops with Illegal instruction
#                                             on a CPU without it)
#   make CROSS_COMPILE=aarch64-linux-gnu-     aarch64, NEON
#   make CROSS_COMPILE=arm-linux-gnueabihf-   armv7-a, NEON, hard float
#   make SIMD=scalar                          the portable path on any target
#   make SIMD=sse | SIMD=avx2 | SIMD=avx512   x86, one ISA alone: SSE4.1 4-wide; the same with
#                                             native 8-wide vectors and FMA; that again for
#                                             AVX-512 (F, VL, DQ, BW: 32 vector registers, EVEX
#                                             forms)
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
SIMD_NATIVE := $(if $(CROSS_COMPILE),sse,$(if $(X86_AVX512),avx512,$(if $(X86_AVX2),avx2,sse)))
# x86-64: the dispatching build (its jumps are x86-64 code; i686 stays sse)
SIMD_DEFAULT := $(if $(filter x86_64%,$(MACHINE)),multi,$(SIMD_NATIVE))
else ifneq ($(filter aarch64% arm%,$(MACHINE)),)
SIMD_NATIVE := neon
SIMD_DEFAULT := neon
else
SIMD_NATIVE := scalar
SIMD_DEFAULT := scalar
endif
SIMD ?= $(SIMD_DEFAULT)
ifeq ($(NATIVE),1)
override SIMD := $(SIMD_NATIVE)
endif
ifeq ($(SIMD),native)
override SIMD := $(SIMD_NATIVE)
endif
ifeq ($(filter $(SIMD),sse avx2 avx512 neon scalar multi),)
$(error SIMD must be multi, native, sse, avx2, avx512, neon or scalar, not '$(SIMD)')
endif
ifeq ($(SIMD),multi)
ifeq ($(filter x86_64%,$(MACHINE)),)
$(error SIMD=multi is for x86-64 targets, not $(MACHINE))
endif
endif

# Each ISA's code-generation flags and simd.h's request (simd/simd.h)
ISA_ARCH_scalar :=
SSE_FLAGS ?= -msse4.1
ISA_ARCH_sse := $(if $(filter x86_64% i686% i386%,$(MACHINE)),$(SSE_FLAGS))
ISA_ARCH_avx2 := -mavx2 -mfma
ISA_ARCH_avx512 := -mavx2 -mfma -mavx512f -mavx512vl -mavx512dq -mavx512bw
ISA_ARCH_neon :=
ISA_DEF_scalar := -DGLINT_SIMD_SCALAR=1
ISA_DEF_sse := -DGLINT_SIMD_SSE=1
ISA_DEF_avx2 := -DGLINT_SIMD_SSE=1 -DGLINT_SIMD_AVX2=1
ISA_DEF_avx512 := -DGLINT_SIMD_SSE=1 -DGLINT_SIMD_AVX2=1 -DGLINT_SIMD_AVX512=1
ISA_DEF_neon := -DGLINT_SIMD_NEON=1
# the dispatching build's copies of the SIMD code, in this order
MULTI_ISAS := scalar sse avx2 avx512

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
# SIMD=multi: everything but the SIMD code for plain x86-64 (no request:
# simd.h takes SSE2 for the few tests that include it), or MULTI_ARCH
# (e.g. -march=x86-64-v2: then the binary needs that). That shared code at
# the x86-64 baseline costs 0.2-3.4% more instructions than the same ISA
# built alone (callgrind, --simd avx2 against SIMD=avx2: bunny and Cornell
# path renders; the kernels themselves count the same)
MULTI_ARCH ?=
ifneq ($(SIMD),multi)
ARCH_FLAGS += $(ISA_ARCH_$(SIMD))
SIMD_DEF := $(ISA_DEF_$(SIMD))
else
ARCH_FLAGS += $(MULTI_ARCH)
SIMD_DEF :=
endif

OPT ?= -O2
CFLAGS_BASE := -std=c11 $(OPT) -g -Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno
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

# The SIMD code: every library source that includes simd/simd.h, itself or
# through headers of src/ that do (simd_hdrs greps until no new header
# turns up). The dispatching build compiles it once per ISA; its link
# checks the dependency files for a source this grep missed.
simd_grep = $(shell grep -l -F -e 'simd.h"' $(1:%=-e '"%"') $(2))
simd_hdrs = $(if $(filter-out $(1),$(2)),$(call simd_hdrs,$(2),$(notdir $(call simd_grep,$(2),src/*.h))),$(1))
SIMD_HDRS := $(call simd_hdrs,,$(notdir $(call simd_grep,,src/*.h)))
ISA_SRC := $(filter-out simd/dispatch.c,$(call simd_grep,$(SIMD_HDRS),$(LIB_SRC)))
ISA_O3_SRC := src/accel_packet.c src/accel_anyhit.c src/accel_stream.c src/accel_block.c
NM ?= $(CROSS_COMPILE)nm
OBJCOPY ?= $(CROSS_COMPILE)objcopy
ISA_OBJ :=
ifeq ($(SIMD),multi)
# the SIMD code's copies, one relocatable object per ISA (simd/isa_copy.sh),
# in the library instead of the single objects
ISA_OBJ := $(MULTI_ISAS:%=$(BUILD)/isa-%.o)
ISA_PARTS := $(foreach i,$(MULTI_ISAS),$(ISA_SRC:%.c=$(BUILD)/isa-$(i)/%.o))
LIB_OBJ := $(filter-out $(ISA_SRC:%.c=$(BUILD)/obj/%.o),$(LIB_OBJ))
endif
MAIN_OBJ := $(BUILD)/obj/src/main.o
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
DEPS := $(LIB_OBJ:.o=.d) $(MAIN_OBJ:.o=.d) $(TEST_BIN:=.d) $(ISA_PARTS:.o=.d)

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
ifeq ($(SIMD),multi)
	@bad=$$(grep -l 'simd/simd\.h' $(filter-out %/simd/dispatch.d,$(LIB_OBJ:.o=.d) $(MAIN_OBJ:.o=.d))); \
	if [ -n "$$bad" ]; then echo "Makefile: compiled once but includes simd/simd.h (the ISA_SRC grep missed it):" $$bad; exit 1; fi
endif
	$(CC) $(ALL_CFLAGS) $(LDFLAGS) -Wl,-Map=$@.map -o $@ $(filter %.o %.a,$^) $(LDLIBS)

$(LIB): $(LIB_OBJ) $(ISA_OBJ)
	@rm -f $@
	$(CROSS_COMPILE)ar rcs $@ $^

# dispatch.c names the target for --version; in the dispatching build it
# includes the generated list of the SIMD code's functions (private: the
# copies it depends on, through that list, do not inherit these flags)
$(BUILD)/obj/simd/dispatch.o: private ALL_CFLAGS += -DGLINT_TARGET='"$(MACHINE)"'
ifeq ($(SIMD),multi)
$(BUILD)/obj/simd/dispatch.o: private ALL_CFLAGS += -DGLINT_SIMD_MULTI=1 -I$(BUILD)
$(BUILD)/obj/simd/dispatch.o: $(BUILD)/isa_syms.h

# One copy of the SIMD code per ISA: each source compiled with the ISA's
# flags into isa-ISA/, linked into isa-ISA.o with its functions renamed
# NAME_ISA; every copy must define the same functions.
define isa_copy
$(BUILD)/isa-$(1)/%.o: %.c
	@mkdir -p $$(dir $$@)
	$$(CC) $$(ALL_CFLAGS) $$(ISA_ARCH_$(1)) $$(ISA_DEF_$(1)) -MMD -MP -c -o $$@ $$<
$(BUILD)/isa-$(1).o: $(ISA_SRC:%.c=$(BUILD)/isa-$(1)/%.o) simd/isa_copy.sh
	CC="$$(CC)" NM="$$(NM)" OBJCOPY="$$(OBJCOPY)" simd/isa_copy.sh $(1) $$@ $$(filter %.o,$$^)
endef
$(foreach i,$(MULTI_ISAS),$(eval $(call isa_copy,$(i))))
$(foreach i,$(MULTI_ISAS),$(ISA_O3_SRC:%.c=$(BUILD)/isa-$(i)/%.o)): ALL_CFLAGS += -O3

$(BUILD)/isa_syms.h: $(ISA_OBJ)
	@for i in $(MULTI_ISAS); do cmp -s $(BUILD)/isa-scalar.syms $(BUILD)/isa-$$i.syms || \
	{ echo "Makefile: the $$i copy of the SIMD code defines other functions than the scalar one:"; \
	  diff $(BUILD)/isa-scalar.syms $(BUILD)/isa-$$i.syms; exit 1; }; done
	sed 's/.*/GLINT_ISA_FN(&)/' $(BUILD)/isa-scalar.syms > $@
endif

# The packet kernels at -O3: 8-ray packets measured 1.1-1.35x faster than at
# -O2 with AVX2 and up to 1.16x with SSE (glint bench, bunny and
# sponza-interior), where the single-ray kernels measured up to 20% slower
# at -O3 and stay at OPT. The later -O wins on gcc's and clang's line.
$(ISA_O3_SRC:%.c=$(BUILD)/obj/%.o): ALL_CFLAGS += -O3

$(LIB_OBJ) $(ISA_PARTS) $(MAIN_OBJ) $(TEST_BIN) $(BUILD)/glint: $(FLAGS_FILE)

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
