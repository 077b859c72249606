/* simd_avx512.h - the 16-wide part of simd.h on AVX-512 (F, VL, DQ, BW): one
 * 512-bit register per vf16 and one mask register per vm16; the 8- and
 * 4-wide parts stay simd_avx2.h and simd_sse.h, EVEX-encoded under
 * -mavx512vl. The API and its contract are those of simd16.h, bit for bit:
 * vminps/vmaxps keep SSE's NaN rule (the second operand when either is
 * NaN), compares write a lane mask, blends pick by it. FMA only in the
 * *_fast fused ops, as on AVX2. */
#ifndef GLINT_SIMD_AVX512_H
#define GLINT_SIMD_AVX512_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd_avx512.h"
#endif

#include <immintrin.h>

typedef __m512 vf16;
typedef __mmask16 vm16;

static inline vf16 vf16_from8(vf8 lo, vf8 hi) { return _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1); }
static inline vf8 vf16_lo(vf16 a) { return _mm512_castps512_ps256(a); }
static inline vf8 vf16_hi(vf16 a) { return _mm512_extractf32x8_ps(a, 1); }
static inline vf16 vf16_set1(float x) { return _mm512_set1_ps(x); }
static inline vf16 vf16_loadu(const float *p) { return _mm512_loadu_ps(p); }
static inline void vf16_storeu(float *p, vf16 a) { _mm512_storeu_ps(p, a); }
#define vf16_splat4(a, I) ((I) == 0 ? _mm512_broadcastss_ps(a) \
	: _mm512_permutexvar_ps(_mm512_set1_epi32(I), _mm512_castps128_ps512(a)))

static inline vf16 vf16_add(vf16 a, vf16 b) { return _mm512_add_ps(a, b); }
static inline vf16 vf16_sub(vf16 a, vf16 b) { return _mm512_sub_ps(a, b); }
static inline vf16 vf16_mul(vf16 a, vf16 b) { return _mm512_mul_ps(a, b); }
static inline vf16 vf16_div(vf16 a, vf16 b) { return _mm512_div_ps(a, b); }
static inline vf16 vf16_min(vf16 a, vf16 b) { return _mm512_min_ps(a, b); }
static inline vf16 vf16_max(vf16 a, vf16 b) { return _mm512_max_ps(a, b); }
static inline vf16 vf16_fmadd_fast(vf16 a, vf16 b, vf16 c) { return _mm512_fmadd_ps(a, b, c); }
static inline vf16 vf16_fmsub_fast(vf16 a, vf16 b, vf16 c) { return _mm512_fmsub_ps(a, b, c); }

static inline vm16 vf16_lt(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
static inline vm16 vf16_le(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
static inline vm16 vf16_gt(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
static inline vm16 vf16_ge(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
static inline vm16 vf16_eq(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
static inline vm16 vf16_ne(vf16 a, vf16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_NEQ_UQ); }

static inline vf16 vf16_select(vm16 m, vf16 a, vf16 b) { return _mm512_mask_blend_ps(m, b, a); }
static inline vm16 vf16_signmask(vf16 a) { return _mm512_movepi32_mask(_mm512_castps_si512(a)); }

static inline vm16 vm16_and(vm16 a, vm16 b) { return (vm16)(a & b); }
static inline vm16 vm16_or(vm16 a, vm16 b) { return (vm16)(a | b); }
static inline vm16 vm16_andnot(vm16 a, vm16 b) { return (vm16)(a & ~b); }
static inline int vm16_movemask(vm16 a) { return (int)a; }
static inline vm16 vm16_from_bits(int b) { return (vm16)b; }

#endif
