/* simd8.h - the 8-wide part of simd.h as two 4-wide halves, for every ISA
 * without a native 8-wide unit (SSE, NEON, scalar). Include simd.h, not this
 * file; simd_avx2.h is the native version of the same API.
 *
 * Types: vf8 (8 x float), vi8 (8 x int32), vm8 (8 x lane mask). Lanes 0-3
 * are the lo half, 4-7 the hi half. Every operation is its vf4 counterpart
 * on each half, so the contract of simd.h (IEEE arithmetic, min/max with
 * SSE's NaN rule, exact division, proper masks) holds lane by lane:
 *
 *   vf8_set1, vf8_from4(lo, hi), vf8_lo, vf8_hi, vf8_loadu, vf8_storeu,
 *   vf8_splat4(a, I) (lane I of the vf4 a in all 8 lanes; I a constant),
 *   vf8_add sub mul div min max, vf8_lt le gt ge eq ne -> vm8, vf8_select,
 *   vf8_signmask(a) (lanes whose sign bit is set, -0 and -NaN included),
 *   vm8_and or andnot(a, b) = a AND NOT b, vm8_movemask (bit i = lane i),
 *   vm8_from_bits, vi8_set1, vi8_loadu, vi8_storeu, vi8_select, vi8_lt,
 *   u16x8_compact(src, mask, dst): src[i] for the set bits i of mask (8
 *   bits), in order, to dst[0..n); returns n; dst needs room for 8 (slots
 *   past n may be overwritten with any value). */
#ifndef GLINT_SIMD8_H
#define GLINT_SIMD8_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd8.h"
#endif

typedef struct { vf4 lo, hi; } vf8;
typedef struct { vi4 lo, hi; } vi8;
typedef struct { vm4 lo, hi; } vm8;

static inline vf8 vf8_from4(vf4 lo, vf4 hi) { vf8 r = { lo, hi }; return r; }
static inline vf4 vf8_lo(vf8 a) { return a.lo; }
static inline vf4 vf8_hi(vf8 a) { return a.hi; }
static inline vf8 vf8_set1(float x) { return vf8_from4(vf4_set1(x), vf4_set1(x)); }
static inline vf8 vf8_loadu(const float *p) { return vf8_from4(vf4_loadu(p), vf4_loadu(p + 4)); }
static inline void vf8_storeu(float *p, vf8 a) { vf4_storeu(p, a.lo); vf4_storeu(p + 4, a.hi); }
#define vf8_splat4(a, I) vf8_from4(vf4_bcast(a, I), vf4_bcast(a, I))

#define GLINT_V8_OP2(name, op4)                                               \
	static inline vf8 name(vf8 a, vf8 b) { vf8 r = { op4(a.lo, b.lo), op4(a.hi, b.hi) }; return r; }
GLINT_V8_OP2(vf8_add, vf4_add)
GLINT_V8_OP2(vf8_sub, vf4_sub)
GLINT_V8_OP2(vf8_mul, vf4_mul)
GLINT_V8_OP2(vf8_div, vf4_div)
GLINT_V8_OP2(vf8_min, vf4_min)
GLINT_V8_OP2(vf8_max, vf4_max)
#undef GLINT_V8_OP2
static inline vf8 vf8_fmadd_fast(vf8 a, vf8 b, vf8 c)
{
	vf8 r = { vf4_fmadd_fast(a.lo, b.lo, c.lo), vf4_fmadd_fast(a.hi, b.hi, c.hi) };
	return r;
}
static inline vf8 vf8_fmsub_fast(vf8 a, vf8 b, vf8 c)
{
	vf8 r = { vf4_fmsub_fast(a.lo, b.lo, c.lo), vf4_fmsub_fast(a.hi, b.hi, c.hi) };
	return r;
}

#define GLINT_V8_CMP(name, op4)                                               \
	static inline vm8 name(vf8 a, vf8 b) { vm8 r = { op4(a.lo, b.lo), op4(a.hi, b.hi) }; return r; }
GLINT_V8_CMP(vf8_lt, vf4_lt)
GLINT_V8_CMP(vf8_le, vf4_le)
GLINT_V8_CMP(vf8_gt, vf4_gt)
GLINT_V8_CMP(vf8_ge, vf4_ge)
GLINT_V8_CMP(vf8_eq, vf4_eq)
GLINT_V8_CMP(vf8_ne, vf4_ne)
#undef GLINT_V8_CMP

static inline vf8 vf8_select(vm8 m, vf8 a, vf8 b)
{
	vf8 r = { vf4_select(m.lo, a.lo, b.lo), vf4_select(m.hi, a.hi, b.hi) };
	return r;
}
static inline vm8 vf8_signmask(vf8 a)
{
	vm8 r = { vi4_as_vm4(vi4_sra(vf4_as_vi4(a.lo), 31)), vi4_as_vm4(vi4_sra(vf4_as_vi4(a.hi), 31)) };
	return r;
}

static inline vm8 vm8_and(vm8 a, vm8 b) { vm8 r = { vm4_and(a.lo, b.lo), vm4_and(a.hi, b.hi) }; return r; }
static inline vm8 vm8_or(vm8 a, vm8 b) { vm8 r = { vm4_or(a.lo, b.lo), vm4_or(a.hi, b.hi) }; return r; }
static inline vm8 vm8_andnot(vm8 a, vm8 b) { vm8 r = { vm4_andnot(a.lo, b.lo), vm4_andnot(a.hi, b.hi) }; return r; }
static inline int vm8_movemask(vm8 a) { return vm4_movemask(a.lo) | vm4_movemask(a.hi) << 4; }
static inline vm8 vm8_from_bits(int b) { vm8 r = { vm4_from_bits(b & 15), vm4_from_bits((b >> 4) & 15) }; return r; }

static inline vi8 vi8_set1(int32_t x) { vi8 r = { vi4_set1(x), vi4_set1(x) }; return r; }
static inline vi8 vi8_select(vm8 m, vi8 a, vi8 b)
{
	vi8 r = { vi4_select(m.lo, a.lo, b.lo), vi4_select(m.hi, a.hi, b.hi) };
	return r;
}
static inline vm8 vi8_lt(vi8 a, vi8 b) { vm8 r = { vi4_lt(a.lo, b.lo), vi4_lt(a.hi, b.hi) }; return r; }
static inline void vi8_storeu(int32_t *p, vi8 a) { vi4_storeu(p, a.lo); vi4_storeu(p + 4, a.hi); }
static inline vi8 vi8_loadu(const int32_t *p) { vi8 r = { vi4_loadu(p), vi4_loadu(p + 4) }; return r; }

/* Branch-free: every src[i] is stored, and the count moves on past the kept. */
static inline int u16x8_compact(const uint16_t *src, int mask, uint16_t *dst)
{
	int n = 0;
	for (int i = 0; i < 8; i++) {
		dst[n] = src[i];
		n += (mask >> i) & 1;
	}
	return n;
}

#endif
