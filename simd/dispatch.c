/* dispatch.c - which ISA's code runs (dispatch.h). */
#define GLINT_SIMD_DETECT 1
#include "simd.h"
#include "dispatch.h"
#include <string.h>

#ifndef GLINT_TARGET
#define GLINT_TARGET "unknown target"
#endif

const char *simd_variant_name(void);   /* variant.c, one per ISA */

static const char *const isa_word[SIMD_ISA_COUNT] = { "scalar", "sse", "avx2", "avx512", "neon" };

const char *simd_isa_word(int isa) { return isa >= 0 && isa < SIMD_ISA_COUNT ? isa_word[isa] : "?"; }

int simd_isa_parse(const char *word)
{
	for (int i = 0; i < SIMD_ISA_COUNT; i++)
		if (!strcmp(word, isa_word[i]))
			return i;
	return !strcmp(word, "sse4.1") ? SIMD_ISA_SSE : -1;
}

const char *simd_isa_name(void) { return simd_variant_name(); }

const char *simd_build_target(void) { return GLINT_TARGET; }

const char *simd_build_compiler(void)
{
#define ISA_STR_(x) #x
#define ISA_STR(x) ISA_STR_(x)
#if defined(__clang__)   /* (__clang_version__ may end in a space or a git hash) */
	return "clang " ISA_STR(__clang_major__) "." ISA_STR(__clang_minor__) "." ISA_STR(__clang_patchlevel__);
#elif defined(__GNUC__)
	return "gcc " __VERSION__;
#else
	return "an unknown C11 compiler";
#endif
}

#if defined(GLINT_SIMD_MULTI)
/* ---- the dispatching x86-64 build ----
 *
 * isa_syms.h (generated in the build folder from nm of the scalar copy) has
 * one GLINT_ISA_FN(name) per global function of the SIMD code; each copy
 * defines name_scalar, name_sse, name_avx2 and name_avx512. For each name:
 * a pointer, and the function `name` itself, one jump through that pointer,
 * so the caller's arguments and the callee's return pass untouched whatever
 * the prototype (System V x86-64: a tail jump leaves every argument
 * register and the stack as the caller set them). The cost is that jump
 * (predicted: the pointer never changes after start-up). The jumps are
 * weak: a test program that compiles a kernel's source into itself
 * (tests/test_accel_stream.c) keeps its own copy, as a single-ISA build's
 * archive lets it. */
#if !defined(__x86_64__)
#error "dispatch.c: SIMD=multi is for x86-64 (its jumps are x86-64 code)"
#endif
#if defined(__CET__) && (__CET__ & 1)
#define ISA_ENDBR "endbr64\n\t"   /* an indirect-branch target under CET's IBT */
#else
#define ISA_ENDBR ""
#endif
#define GLINT_ISA_FN(name)                                                                          \
	extern void name##_scalar(void), name##_sse(void), name##_avx2(void), name##_avx512(void);  \
	__attribute__((visibility("hidden"))) void (*glint_isa_to_##name)(void) = name##_scalar;   \
	__asm__(".pushsection .text\n\t.weak " #name "\n\t.type " #name ", @function\n\t.p2align 4\n" \
		#name ":\n\t" ISA_ENDBR "jmp *glint_isa_to_" #name "(%rip)\n\t.size " #name ", .-" #name \
		"\n\t.popsection");
#include "isa_syms.h"
#undef GLINT_ISA_FN

static int isa_now = SIMD_ISA_SCALAR;

int simd_isa_multi(void) { return 1; }

int simd_isa_runs(int isa)
{
	unsigned cpu = simd_x86_cpu();
	switch (isa) {
	case SIMD_ISA_SCALAR: return 1;
	case SIMD_ISA_SSE: return (cpu & SIMD_X86_SSE41) != 0;
	case SIMD_ISA_AVX2: return (cpu & SIMD_X86_AVX2) != 0;
	case SIMD_ISA_AVX512: return (cpu & SIMD_X86_AVX512) != 0;
	default: return 0;
	}
}

static void isa_point(int isa)
{
	switch (isa) {
#define GLINT_ISA_FN(name) glint_isa_to_##name = name##_scalar;
	case SIMD_ISA_SCALAR:
#include "isa_syms.h"
		break;
#undef GLINT_ISA_FN
#define GLINT_ISA_FN(name) glint_isa_to_##name = name##_sse;
	case SIMD_ISA_SSE:
#include "isa_syms.h"
		break;
#undef GLINT_ISA_FN
#define GLINT_ISA_FN(name) glint_isa_to_##name = name##_avx2;
	case SIMD_ISA_AVX2:
#include "isa_syms.h"
		break;
#undef GLINT_ISA_FN
#define GLINT_ISA_FN(name) glint_isa_to_##name = name##_avx512;
	case SIMD_ISA_AVX512:
#include "isa_syms.h"
		break;
#undef GLINT_ISA_FN
	default:
		return;
	}
	isa_now = isa;
}

/* Before main (and before any test program's main): the best ISA this CPU
 * runs, so nothing can call the SIMD code before the pointers are set. */
__attribute__((constructor)) static void isa_pick_best(void)
{
	int best = SIMD_ISA_SCALAR;
	for (int isa = SIMD_ISA_SSE; isa <= SIMD_ISA_AVX512; isa++)
		if (simd_isa_runs(isa))
			best = isa;
	isa_point(best);
}

static const char *isa_missing(int isa)
{
	switch (isa) {
	case SIMD_ISA_SSE: return "this CPU has no SSE4.1";
	case SIMD_ISA_AVX2: return "this CPU has no AVX2 and FMA (or the OS does not enable AVX)";
	case SIMD_ISA_AVX512:
		return "this CPU has no AVX-512 F, VL, DQ and BW (or the OS does not enable AVX-512)";
	default: return "this build is for x86-64: its ISAs are scalar, sse, avx2 and avx512";
	}
}

const char *simd_isa_use(int isa)
{
	if (!simd_isa_runs(isa))
		return isa_missing(isa);
	if (isa != isa_now)
		isa_point(isa);
	return NULL;
}

#else
/* ---- a single-ISA build: the one ISA it was compiled for ---- */
#if defined(GLINT_SIMD_AVX512)
#define ISA_BUILT SIMD_ISA_AVX512
#elif defined(GLINT_SIMD_AVX2)
#define ISA_BUILT SIMD_ISA_AVX2
#elif defined(GLINT_SIMD_SSE)
#define ISA_BUILT SIMD_ISA_SSE
#elif defined(GLINT_SIMD_NEON)
#define ISA_BUILT SIMD_ISA_NEON
#else
#define ISA_BUILT SIMD_ISA_SCALAR
#endif

int simd_isa_multi(void) { return 0; }

int simd_isa_runs(int isa) { return isa == ISA_BUILT; }

const char *simd_isa_use(int isa)
{
	if (isa == ISA_BUILT)
		return NULL;
	return "this glint is a single-ISA build (" GLINT_SIMD_NAME "): the default x86-64 build (make, "
	       "SIMD=multi) has scalar, sse, avx2 and avx512; SIMD=... builds another one alone";
}
#endif
