/* simd16.h - the 16-wide part of simd.h as two 8-wide halves, for every ISA
 * without a native 16-wide unit. Include simd.h, not this file;
 * simd_avx512.h is the native version of the same API.
 *
 * Types: vf16 (16 x float), vm16 (16 x lane mask). Lanes 0-7 are the lo
 * half, 8-15 the hi half. Every operation is its vf8 counterpart on each
 * half, so simd8.h's contract holds lane by lane:
 *
 *   vf16_set1, vf16_from8(lo, hi), vf16_lo, vf16_hi, vf16_loadu,
 *   vf16_storeu, vf16_splat4(a, I) (lane I of the vf4 a in all 16 lanes; I
 *   a constant), vf16_add sub mul div min max, vf16_fmadd_fast,
 *   vf16_fmsub_fast, vf16_lt le gt ge eq ne -> vm16, vf16_select,
 *   vf16_signmask, vm16_and or andnot, vm16_movemask (bit i = lane i),
 *   vm16_from_bits.
 *
 * The kernels use 16 lanes only where they are one register (AVX-512:
 * GLINT_SIMD_NATIVE16); these halves exist so that the tests and any code
 * written for 16 lanes build and agree on every ISA. */
#ifndef GLINT_SIMD16_H
#define GLINT_SIMD16_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd16.h"
#endif

typedef struct { vf8 lo, hi; } vf16;
typedef struct { vm8 lo, hi; } vm16;

static inline vf16 vf16_from8(vf8 lo, vf8 hi) { vf16 r = { lo, hi }; return r; }
static inline vf8 vf16_lo(vf16 a) { return a.lo; }
static inline vf8 vf16_hi(vf16 a) { return a.hi; }
static inline vf16 vf16_set1(float x) { return vf16_from8(vf8_set1(x), vf8_set1(x)); }
static inline vf16 vf16_loadu(const float *p) { return vf16_from8(vf8_loadu(p), vf8_loadu(p + 8)); }
static inline void vf16_storeu(float *p, vf16 a) { vf8_storeu(p, a.lo); vf8_storeu(p + 8, a.hi); }
#define vf16_splat4(a, I) vf16_from8(vf8_splat4(a, I), vf8_splat4(a, I))

#define GLINT_V16_OP2(name, op8)                                              \
	static inline vf16 name(vf16 a, vf16 b) { vf16 r = { op8(a.lo, b.lo), op8(a.hi, b.hi) }; return r; }
GLINT_V16_OP2(vf16_add, vf8_add)
GLINT_V16_OP2(vf16_sub, vf8_sub)
GLINT_V16_OP2(vf16_mul, vf8_mul)
GLINT_V16_OP2(vf16_div, vf8_div)
GLINT_V16_OP2(vf16_min, vf8_min)
GLINT_V16_OP2(vf16_max, vf8_max)
#undef GLINT_V16_OP2
static inline vf16 vf16_fmadd_fast(vf16 a, vf16 b, vf16 c)
{
	vf16 r = { vf8_fmadd_fast(a.lo, b.lo, c.lo), vf8_fmadd_fast(a.hi, b.hi, c.hi) };
	return r;
}
static inline vf16 vf16_fmsub_fast(vf16 a, vf16 b, vf16 c)
{
	vf16 r = { vf8_fmsub_fast(a.lo, b.lo, c.lo), vf8_fmsub_fast(a.hi, b.hi, c.hi) };
	return r;
}

#define GLINT_V16_CMP(name, op8)                                              \
	static inline vm16 name(vf16 a, vf16 b) { vm16 r = { op8(a.lo, b.lo), op8(a.hi, b.hi) }; return r; }
GLINT_V16_CMP(vf16_lt, vf8_lt)
GLINT_V16_CMP(vf16_le, vf8_le)
GLINT_V16_CMP(vf16_gt, vf8_gt)
GLINT_V16_CMP(vf16_ge, vf8_ge)
GLINT_V16_CMP(vf16_eq, vf8_eq)
GLINT_V16_CMP(vf16_ne, vf8_ne)
#undef GLINT_V16_CMP

static inline vf16 vf16_select(vm16 m, vf16 a, vf16 b)
{
	vf16 r = { vf8_select(m.lo, a.lo, b.lo), vf8_select(m.hi, a.hi, b.hi) };
	return r;
}
static inline vm16 vf16_signmask(vf16 a) { vm16 r = { vf8_signmask(a.lo), vf8_signmask(a.hi) }; return r; }

static inline vm16 vm16_and(vm16 a, vm16 b) { vm16 r = { vm8_and(a.lo, b.lo), vm8_and(a.hi, b.hi) }; return r; }
static inline vm16 vm16_or(vm16 a, vm16 b) { vm16 r = { vm8_or(a.lo, b.lo), vm8_or(a.hi, b.hi) }; return r; }
static inline vm16 vm16_andnot(vm16 a, vm16 b) { vm16 r = { vm8_andnot(a.lo, b.lo), vm8_andnot(a.hi, b.hi) }; return r; }
static inline int vm16_movemask(vm16 a) { return vm8_movemask(a.lo) | vm8_movemask(a.hi) << 8; }
static inline vm16 vm16_from_bits(int b) { vm16 r = { vm8_from_bits(b & 255), vm8_from_bits((b >> 8) & 255) }; return r; }

#endif
