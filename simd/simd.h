/* simd.h - glint's SIMD layer: one 4-wide API over SSE, NEON and plain C.
 *
 * Types (the same names on every ISA):
 *   vf4  4 x float        vi4  4 x int32        vm4  4 x lane mask (all ones / all zeros)
 * Lane 0 is the lowest address of a load and the first argument of setr.
 *
 * Choosing the ISA. This header is the only place in glint that looks at the
 * target. The Makefile defines exactly one of GLINT_SIMD_SSE, GLINT_SIMD_NEON,
 * GLINT_SIMD_SCALAR (=1), GLINT_SIMD_AVX2 beside SSE for SIMD=avx2, and
 * GLINT_SIMD_AVX512 beside both for SIMD=avx512 (the AVX2 code compiled for
 * AVX-512 F, VL, DQ and BW: 32 vector registers and EVEX forms);
 * the request is checked against the compiler's own
 * macros (__SSE2__, __SSE4_1__, __ARM_NEON, __aarch64__) and a request the
 * target cannot honour is a compile error. With no request (a program built
 * outside the Makefile) the best available ISA is picked. GLINT_SIMD_NAME is a
 * string naming what was chosen ("avx512", "avx2", "sse4.1", "sse2",
 * "neon-a64", "neon-a32", "scalar"); GLINT_SIMD_SSE41 is 1 when the SSE4.1 paths are in use.
 *
 * The contract (what the tests in tests/test_simd.c check on every target,
 * bit for bit against a scalar loop unless said otherwise):
 *
 *   loads/stores   vf4_load/vf4_store need 16-byte alignment, vf4_loadu/storeu
 *                  do not; vi4_* the same. vi4_load_u8(p) zero-extends 4 bytes.
 *   construction   vf4_set1(x), vf4_setr(a,b,c,d) (lane 0 = a), vf4_zero();
 *                  vi4_set1, vi4_setr, vi4_zero; vm4_true(), vm4_false(),
 *                  vm4_from_bits(b) (lane i set when bit i of b is set).
 *   arithmetic     add sub mul div: IEEE single, round to nearest.
 *                  vf4_madd(a,b,c) = a*b + c computed as a multiply THEN an add
 *                  (two roundings) on every ISA, never fused, so that it gives
 *                  the same bits as the scalar C the tree compiles with
 *                  -ffp-contract=off. There is no fused op in this API.
 *                  vf4_msub(a,b,c) = a*b - c, vf4_nmadd(a,b,c) = c - a*b, likewise.
 *   fused, fast    vf4_fmadd_fast(a,b,c) = a*b + c and vf4_fmsub_fast(a,b,c) =
 *                  a*b - c: one rounding where the build has a fused
 *                  multiply-add (GLINT_SIMD_FUSED: AVX2 with FMA, aarch64
 *                  NEON), a multiply then an add elsewhere. So NOT bit-exact
 *                  across ISAs; the tests check each lane against the one
 *                  or the other. For culling only (the traversal's slab
 *                  test, whose boxes are padded well beyond a rounding, see
 *                  src/bvh.h), or where the product is exact and both forms
 *                  agree (the node plane decode). vf8_* likewise.
 *   min / max      vf4_min(a,b) = a < b ? a : b, vf4_max(a,b) = a > b ? a : b,
 *                  exactly SSE's minps/maxps: when either input is NaN, or both
 *                  are zeros of any sign, the result is b. NEON's vminq/vmaxq
 *                  differ (NaN propagation, -0 < +0), so NEON uses compare +
 *                  select. The operand order is therefore significant: slab
 *                  tests put the value that should win on NaN second.
 *   reciprocal     vf4_rcp(x) = 1/x exactly (a division). vf4_rcp_fast(x) is
 *                  the hardware estimate refined by Newton-Raphson (one step on
 *                  SSE, two on NEON): relative error below 2^-20, NOT bit-exact
 *                  across ISAs, defined for normal x with 2^-125 < |x| < 2^125.
 *                  vf4_rsqrt_fast(x) ~ 1/sqrt(x) the same way (x normal, > 0).
 *   sqrt abs neg   vf4_sqrt correctly rounded; vf4_abs clears the sign bit,
 *                  vf4_neg flips it (NaN, zeros and infinities included).
 *   compares       vf4_lt le gt ge eq ne -> vm4; IEEE: false with a NaN except
 *                  ne, which is true. -0 == +0.
 *   masks          vm4_and or xor not, vm4_andnot(a,b) = a AND NOT b (note: the
 *                  reverse of SSE's andnot operand order), vm4_movemask (bit i =
 *                  lane i), vm4_any / vm4_all / vm4_none.
 *   select         vf4_select(m,a,b) = m ? a : b per lane (m must be a proper
 *                  mask: SSE4.1 looks at the sign bit only, the others at all
 *                  bits); vi4_select likewise.
 *   integers       vi4_add sub mul (low 32 bits, wrapping), and or xor,
 *                  vi4_andnot(a,b) = a & ~b, vi4_sll/srl/sra(a,n) with 0 <= n <= 31
 *                  (srl logical, sra arithmetic), vi4_eq lt gt -> vm4,
 *                  vi4_min/max (signed).
 *   conversion     vf4_from_vi4 (rounds to nearest even, exact below 2^24),
 *                  vi4_from_vf4_trunc (toward zero; defined for |x| < 2^31 only:
 *                  SSE gives 0x80000000 outside, NEON saturates), vi4_from_vf4_round
 *                  (nearest, ties to even; defined for |x| < 2^22 only).
 *                  Reinterpretation (no conversion): vf4_as_vi4, vi4_as_vf4,
 *                  vm4_as_vi4, vi4_as_vm4.
 *   lanes          vf4_get(a, I) / vi4_get(a, I) with a constant I; vf4_x(a) =
 *                  lane 0; vf4_bcast(a, I) = lane I in every lane;
 *                  vf4_shuffle(a, I0, I1, I2, I3) = (a[I0], a[I1], a[I2], a[I3])
 *                  with constant indices (same for vi4_shuffle). These are
 *                  macros: pass a plain variable or expression without side
 *                  effects.
 *   horizontal     vf4_hmin(a) = min(min(a0,a2), min(a1,a3)) and vf4_hmax the
 *                  same with max, with vf4_min's NaN/zero rules; vf4_hmin4 /
 *                  vf4_hmax4 give it broadcast in every lane.
 *   transpose      vf4_transpose(&r0, &r1, &r2, &r3): rows become columns.
 *   8 lanes        vf8 / vi8 / vm8 (simd8.h lists them): the same contract
 *                  lane by lane; native on AVX2 (SIMD=avx2: GLINT_SIMD_SSE
 *                  plus GLINT_SIMD_AVX2), two 4-wide halves elsewhere. For
 *                  8-ray packets, whose node and triangle tests then cost
 *                  one instruction per 8 rays on AVX2. GLINT_SIMD_PACKETS_PAY
 *                  says whether streams should form packets on this ISA.
 *   16 lanes       vf16 / vm16 (simd16.h lists them): the same again, native
 *                  on AVX-512 (SIMD=avx512: GLINT_SIMD_NATIVE16), two vf8
 *                  halves elsewhere.
 *
 * Special values. NaN results are NaN on every ISA but the payload and sign
 * of a NaN are not specified (armv7 NEON returns the default NaN). Denormals
 * are kept (IEEE) on SSE, aarch64 NEON and scalar; ARMv7 NEON arithmetic and
 * compares always flush denormal inputs and outputs to zero (the Advanced SIMD
 * "standard FPSCR" behaviour, whatever the FPSCR says). On armv7 the results
 * with denormal inputs or outputs may therefore be those of the flushed
 * operands; everything else is bit-exact there too. armv7 NEON has no vector
 * divide or square root: vf4_div and vf4_sqrt run the VFP's correctly rounded
 * scalar instructions lane by lane (bit-exact, slower; traversal divides once
 * per ray).
 *
 * Everything is static inline; nothing allocates or calls the OS. */
#ifndef GLINT_SIMD_H
#define GLINT_SIMD_H

#include <stdint.h>
#include <string.h>

#if (defined(GLINT_SIMD_SSE) + defined(GLINT_SIMD_NEON) + defined(GLINT_SIMD_SCALAR)) > 1
#error "simd.h: define only one of GLINT_SIMD_SSE, GLINT_SIMD_NEON, GLINT_SIMD_SCALAR"
#endif

#if !defined(GLINT_SIMD_SSE) && !defined(GLINT_SIMD_NEON) && !defined(GLINT_SIMD_SCALAR)
#if defined(__SSE2__)
#define GLINT_SIMD_SSE 1
#elif defined(__ARM_NEON)
#define GLINT_SIMD_NEON 1
#else
#define GLINT_SIMD_SCALAR 1
#endif
#endif

#if defined(GLINT_SIMD_AVX2) && !defined(GLINT_SIMD_SSE)
#error "simd.h: GLINT_SIMD_AVX2 is an addition to GLINT_SIMD_SSE (the Makefile's SIMD=avx2 sets both)"
#endif
#if defined(GLINT_SIMD_AVX2) && !defined(__AVX2__)
#error "simd.h: SIMD=avx2 requested but the compiler does not target AVX2 (no __AVX2__); pass -mavx2 or use SIMD=sse"
#endif
#if defined(GLINT_SIMD_AVX512) && !defined(GLINT_SIMD_AVX2)
#error "simd.h: GLINT_SIMD_AVX512 is an addition to GLINT_SIMD_AVX2 (the Makefile's SIMD=avx512 sets all three)"
#endif
#if defined(GLINT_SIMD_AVX512) && !(defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__) && defined(__AVX512BW__))
#error "simd.h: SIMD=avx512 requested but the compiler does not target AVX-512 F, VL, DQ and BW; pass -mavx512f -mavx512vl -mavx512dq -mavx512bw or use SIMD=avx2"
#endif

/* A fused multiply-add in this build (the *_fast fused ops): x86 with FMA3
 * (the Makefile passes -mfma with SIMD=avx2), aarch64. */
#if (defined(GLINT_SIMD_SSE) && defined(__FMA__)) || (defined(GLINT_SIMD_NEON) && defined(__aarch64__))
#define GLINT_SIMD_FUSED 1
#else
#define GLINT_SIMD_FUSED 0
#endif

#if defined(GLINT_SIMD_SSE)
#if !defined(__SSE2__)
#error "simd.h: SIMD=sse requested but the compiler does not target SSE2 (no __SSE2__); use SIMD=scalar or an x86 compiler"
#endif
#if defined(GLINT_SIMD_AVX512)
#define GLINT_SIMD_SSE41 1
#define GLINT_SIMD_NAME "avx512"
#elif defined(GLINT_SIMD_AVX2)
#define GLINT_SIMD_SSE41 1
#define GLINT_SIMD_NAME "avx2"
#elif defined(__SSE4_1__)
#define GLINT_SIMD_SSE41 1
#define GLINT_SIMD_NAME "sse4.1"
#else
#define GLINT_SIMD_SSE41 0
#define GLINT_SIMD_NAME "sse2"
#endif
#include "simd_sse.h"
#elif defined(GLINT_SIMD_NEON)
#if !defined(__ARM_NEON)
#error "simd.h: SIMD=neon requested but the compiler does not target NEON (no __ARM_NEON); on armv7 pass -mfpu=neon -mfloat-abi=hard, or use SIMD=scalar"
#endif
#if defined(__aarch64__)
#define GLINT_SIMD_NAME "neon-a64"
#else
#define GLINT_SIMD_NAME "neon-a32"
#define GLINT_SIMD_PACKETS_PAY 0
#define GLINT_SIMD_FTZ 1           /* vector arithmetic flushes denormals (above) */
#endif
#include "simd_neon.h"
#elif defined(GLINT_SIMD_SCALAR)
#define GLINT_SIMD_NAME "scalar"
#if defined(__arm__)
#define GLINT_SIMD_PACKETS_PAY 0   /* 32-bit ARM: as armv7 NEON below */
#endif
#include "simd_scalar.h"
#endif

/* Whether tracing coherent rays as packets beats tracing them one by one,
 * so that streams form packets (accel_packet.c): not on armv7 NEON, whose
 * division runs lane by lane on the VFP, whose movemask takes several
 * instructions and whose 16 Q registers do not hold an 8-ray packet's
 * state (tests/bench.sh's qemu counts on the teapot: armv7 NEON packets
 * 1.09 / 1.25 / 1.19x the instructions per ray of single rays on primary /
 * bounce / shadow rays, armv7 scalar 1.5-1.8x, where the other targets'
 * packets take fewer). */
#ifndef GLINT_SIMD_PACKETS_PAY
#define GLINT_SIMD_PACKETS_PAY 1
#endif
/* 1 where vector arithmetic flushes denormals (armv7 NEON), so that code
 * that must give the scalar C's bits for every input can stay scalar there. */
#ifndef GLINT_SIMD_FTZ
#define GLINT_SIMD_FTZ 0
#endif

/* 1 where vf8 is one register (AVX2), so that an 8-lane form of a 4-lane
 * loop halves its instructions; 0 where vf8 is two vf4, which would only
 * add the transposes (the block traversal's node test, accel_block.c:
 * measured 1.1-1.3x faster with AVX2 and 0.85-0.95x with SSE). */
#if defined(GLINT_SIMD_AVX2)
#define GLINT_SIMD_NATIVE8 1
#else
#define GLINT_SIMD_NATIVE8 0
#endif

/* The fused ops where the build has no fused multiply-add: madd and msub,
 * once for every ISA (the ISA files define only their fused forms). */
#if !GLINT_SIMD_FUSED
static inline vf4 vf4_fmadd_fast(vf4 a, vf4 b, vf4 c) { return vf4_madd(a, b, c); }
static inline vf4 vf4_fmsub_fast(vf4 a, vf4 b, vf4 c) { return vf4_sub(vf4_mul(a, b), c); }
#endif

/* The 8-wide types: native on AVX2, two 4-wide halves everywhere else. */
#if defined(GLINT_SIMD_AVX2)
#include "simd_avx2.h"
#else
#include "simd8.h"
#endif

/* 1 where vf16 is one register (AVX-512), so that a kernel whose packets
 * stay coherent over 16 rays (any-hit packets, accel_anyhit.c) takes 16 lanes
 * at a step; where vf16 is two vf8 that would only double the work of the
 * lanes that part. */
#if defined(GLINT_SIMD_AVX512)
#define GLINT_SIMD_NATIVE16 1
#include "simd_avx512.h"
#else
#define GLINT_SIMD_NATIVE16 0
#include "simd16.h"
#endif

/* Derived operations, the same on every ISA. */
static inline vf4 vf4_msub(vf4 a, vf4 b, vf4 c) { return vf4_sub(vf4_mul(a, b), c); }
static inline vf4 vf4_nmadd(vf4 a, vf4 b, vf4 c) { return vf4_sub(c, vf4_mul(a, b)); }
static inline vf4 vf4_rcp(vf4 a) { return vf4_div(vf4_set1(1.0f), a); }
static inline vm4 vm4_not(vm4 a) { return vm4_xor(a, vm4_true()); }
static inline int vm4_none(vm4 a) { return !vm4_any(a); }
static inline vf4 vf4_clamp(vf4 x, vf4 lo, vf4 hi) { return vf4_min(vf4_max(x, lo), hi); }

/* Horizontal min / max: the pairwise tree written in the header comment. */
static inline vf4 vf4_hmin4(vf4 a)
{
	vf4 m = vf4_min(a, vf4_shuffle(a, 2, 3, 0, 1));
	return vf4_min(vf4_bcast(m, 0), vf4_bcast(m, 1));
}
static inline vf4 vf4_hmax4(vf4 a)
{
	vf4 m = vf4_max(a, vf4_shuffle(a, 2, 3, 0, 1));
	return vf4_max(vf4_bcast(m, 0), vf4_bcast(m, 1));
}
static inline float vf4_hmin(vf4 a) { return vf4_x(vf4_hmin4(a)); }
static inline float vf4_hmax(vf4 a) { return vf4_x(vf4_hmax4(a)); }

/* ---- the CPU at run time (x86 only; simd/dispatch.c asks, with
 * GLINT_SIMD_DETECT defined before including this header) ----
 *
 * Which of glint's x86 ISAs this CPU and OS run, as SIMD_X86_* bits. An
 * instruction set counts only when the CPU has it (CPUID) AND the OS saves
 * its registers on a context switch (XCR0, read with XGETBV once CPUID says
 * OSXSAVE): Intel SDM vol. 1, 13.3 for AVX (XMM and YMM state, bits 1-2)
 * and 15.2 for AVX-512 (opmask, ZMM_Hi256 and Hi16_ZMM, bits 5-7).
 * AVX2 is counted with FMA (SIMD=avx2 compiles with -mfma), AVX-512 as the
 * F, VL, DQ and BW subsets SIMD=avx512 compiles for. <cpuid.h> is gcc's and
 * clang's own header, not the OS's. */
#if defined(GLINT_SIMD_DETECT) && (defined(__x86_64__) || defined(__i386__))
#include <cpuid.h>
enum { SIMD_X86_SSE41 = 1, SIMD_X86_AVX2 = 2, SIMD_X86_AVX512 = 4 };
static inline unsigned simd_x86_cpu(void)
{
	unsigned a, b, c, d, r = 0;
	if (!__get_cpuid(1, &a, &b, &c, &d))
		return 0;
	if (c & bit_SSE4_1)
		r |= SIMD_X86_SSE41;
	unsigned fma = c & bit_FMA;
	if (!(r & SIMD_X86_SSE41) || !(c & bit_OSXSAVE) || !(c & bit_AVX))
		return r;
	unsigned xcr0, xcr0_hi;
	__asm__ volatile("xgetbv" : "=a"(xcr0), "=d"(xcr0_hi) : "c"(0));
	(void)xcr0_hi;
	if ((xcr0 & 0x6) != 0x6 || __get_cpuid_max(0, NULL) < 7)
		return r;
	__cpuid_count(7, 0, a, b, c, d);
	if (!(b & bit_AVX2) || !fma)
		return r;
	r |= SIMD_X86_AVX2;
	unsigned avx512 = bit_AVX512F | bit_AVX512VL | bit_AVX512DQ | bit_AVX512BW;
	if ((xcr0 & 0xe6) == 0xe6 && (b & avx512) == avx512)
		r |= SIMD_X86_AVX512;
	return r;
}
#endif

#endif
