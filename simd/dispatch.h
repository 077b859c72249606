/* dispatch.h - which ISA's code runs.
 *
 * Every object that includes simd.h (the accelerator kernels, the BVH
 * build, the samplers, explain) is the SIMD code. A single-ISA build
 * (make SIMD=sse|avx2|avx512|neon|scalar, or NATIVE=1) compiles it once and
 * runs that. The dispatching x86-64 build (SIMD=multi, the default there)
 * compiles it once per ISA (scalar, SSE4.1, AVX2, AVX-512), each copy's
 * global functions renamed with the ISA as suffix (the Makefile, with
 * objcopy: the sources are not touched), and dispatch.c puts a jump through
 * a pointer under every plain name. The pointers are set before main from
 * CPUID to the best ISA the CPU runs, as Embree does; --simd sets them again
 * while the flags are read, before any of that code has run.
 *
 * No OS call, no allocation; call simd_isa_use only before the first
 * render (it is not thread-safe, nor meant to change an ISA mid-render: a
 * BVH and a workspace are laid out by the ISA that built them). */
#ifndef GLINT_SIMD_DISPATCH_H
#define GLINT_SIMD_DISPATCH_H

enum simd_isa { SIMD_ISA_SCALAR, SIMD_ISA_SSE, SIMD_ISA_AVX2, SIMD_ISA_AVX512, SIMD_ISA_NEON, SIMD_ISA_COUNT };

/* The ISA in use as GLINT_SIMD_NAME spells it ("avx2", "sse4.1", "neon-a64",
 * "scalar"), told by the code that runs (simd/variant.c, built per ISA). */
const char *simd_isa_name(void);
/* 1 in the dispatching build, 0 in a single-ISA one. */
int simd_isa_multi(void);
/* --simd's word for an ISA ("scalar", "sse", "avx2", "avx512", "neon"), and back
 * (-1 for an unknown word; "sse4.1" is taken for "sse"). */
const char *simd_isa_word(int isa);
int simd_isa_parse(const char *word);
/* 1 when this binary has the ISA's code and this CPU runs it. */
int simd_isa_runs(int isa);
/* Run the ISA's code from now on: NULL when done, else why not (a sentence
 * without "glint:" or a final period; nothing changed). */
const char *simd_isa_use(int isa);
/* The target and compiler this binary was built for and with, for --version:
 * "x86_64, gcc 13.2.0" (the target as the compiler's macros tell it). */
const char *simd_build_target(void);
const char *simd_build_compiler(void);

#endif
