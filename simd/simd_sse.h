/* simd_sse.h - the SSE2 backend of simd.h, with SSE4.1 paths (blendv,
 * pmulld, pminsd, pmovzxbd) when the compiler targets SSE4.1. Include simd.h,
 * not this file; the contract is written there. */
#ifndef GLINT_SIMD_SSE_H
#define GLINT_SIMD_SSE_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd_sse.h"
#endif

#include <emmintrin.h>
#if GLINT_SIMD_SSE41
#include <smmintrin.h>
#endif
#if GLINT_SIMD_FUSED
#include <immintrin.h>   /* the FMA3 intrinsics */
#endif

typedef __m128 vf4;
typedef __m128i vi4;
typedef __m128 vm4;   /* lanes all ones / all zeros, kept in the float domain for blendv */

/* Loads and stores. */
static inline vf4 vf4_load(const float *p) { return _mm_load_ps(p); }
static inline vf4 vf4_loadu(const float *p) { return _mm_loadu_ps(p); }
static inline void vf4_store(float *p, vf4 a) { _mm_store_ps(p, a); }
static inline void vf4_storeu(float *p, vf4 a) { _mm_storeu_ps(p, a); }
static inline vi4 vi4_load(const int32_t *p) { return _mm_load_si128((const __m128i *)(const void *)p); }
static inline vi4 vi4_loadu(const int32_t *p) { return _mm_loadu_si128((const __m128i *)(const void *)p); }
static inline void vi4_store(int32_t *p, vi4 a) { _mm_store_si128((__m128i *)(void *)p, a); }
static inline void vi4_storeu(int32_t *p, vi4 a) { _mm_storeu_si128((__m128i *)(void *)p, a); }
static inline vi4 vi4_load_u8(const uint8_t *p)
{
	int32_t w;
	memcpy(&w, p, 4);
	__m128i b = _mm_cvtsi32_si128(w);
#if GLINT_SIMD_SSE41
	return _mm_cvtepu8_epi32(b);
#else
	__m128i z = _mm_setzero_si128();
	return _mm_unpacklo_epi16(_mm_unpacklo_epi8(b, z), z);
#endif
}

/* Construction. */
static inline vf4 vf4_set1(float x) { return _mm_set1_ps(x); }
static inline vf4 vf4_setr(float a, float b, float c, float d) { return _mm_setr_ps(a, b, c, d); }
static inline vf4 vf4_zero(void) { return _mm_setzero_ps(); }
static inline vi4 vi4_set1(int32_t x) { return _mm_set1_epi32(x); }
static inline vi4 vi4_setr(int32_t a, int32_t b, int32_t c, int32_t d) { return _mm_setr_epi32(a, b, c, d); }
static inline vi4 vi4_zero(void) { return _mm_setzero_si128(); }
static inline vm4 vm4_true(void) { return _mm_castsi128_ps(_mm_set1_epi32(-1)); }
static inline vm4 vm4_false(void) { return _mm_setzero_ps(); }
static inline vm4 vm4_from_bits(int bits)
{
	__m128i sel = _mm_setr_epi32(1, 2, 4, 8);
	return _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(bits), sel), sel));
}

/* Arithmetic. madd is a multiply then an add, never fused (see simd.h). */
static inline vf4 vf4_add(vf4 a, vf4 b) { return _mm_add_ps(a, b); }
static inline vf4 vf4_sub(vf4 a, vf4 b) { return _mm_sub_ps(a, b); }
static inline vf4 vf4_mul(vf4 a, vf4 b) { return _mm_mul_ps(a, b); }
static inline vf4 vf4_div(vf4 a, vf4 b) { return _mm_div_ps(a, b); }
static inline vf4 vf4_madd(vf4 a, vf4 b, vf4 c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
#if GLINT_SIMD_FUSED   /* else simd.h gives them as madd / msub */
static inline vf4 vf4_fmadd_fast(vf4 a, vf4 b, vf4 c) { return _mm_fmadd_ps(a, b, c); }
static inline vf4 vf4_fmsub_fast(vf4 a, vf4 b, vf4 c) { return _mm_fmsub_ps(a, b, c); }
#endif
/* minps/maxps are the reference semantics: a < b ? a : b, a > b ? a : b. */
static inline vf4 vf4_min(vf4 a, vf4 b) { return _mm_min_ps(a, b); }
static inline vf4 vf4_max(vf4 a, vf4 b) { return _mm_max_ps(a, b); }
static inline vf4 vf4_sqrt(vf4 a) { return _mm_sqrt_ps(a); }
static inline vf4 vf4_abs(vf4 a) { return _mm_and_ps(a, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))); }
static inline vf4 vf4_neg(vf4 a) { return _mm_xor_ps(a, _mm_castsi128_ps(_mm_set1_epi32((int32_t)0x80000000u))); }
/* rcpps has 12 bits; one Newton step x1 = x0 (2 - a x0) gives about 22. */
static inline vf4 vf4_rcp_fast(vf4 a)
{
	vf4 x = _mm_rcp_ps(a);
	return _mm_mul_ps(x, _mm_sub_ps(_mm_set1_ps(2.0f), _mm_mul_ps(a, x)));
}
/* rsqrtps, then y1 = y0 (1.5 - 0.5 a y0^2). */
static inline vf4 vf4_rsqrt_fast(vf4 a)
{
	vf4 y = _mm_rsqrt_ps(a);
	vf4 h = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), a), _mm_mul_ps(y, y));
	return _mm_mul_ps(y, _mm_sub_ps(_mm_set1_ps(1.5f), h));
}

/* Compares. */
static inline vm4 vf4_lt(vf4 a, vf4 b) { return _mm_cmplt_ps(a, b); }
static inline vm4 vf4_le(vf4 a, vf4 b) { return _mm_cmple_ps(a, b); }
static inline vm4 vf4_gt(vf4 a, vf4 b) { return _mm_cmpgt_ps(a, b); }
static inline vm4 vf4_ge(vf4 a, vf4 b) { return _mm_cmpge_ps(a, b); }
static inline vm4 vf4_eq(vf4 a, vf4 b) { return _mm_cmpeq_ps(a, b); }
static inline vm4 vf4_ne(vf4 a, vf4 b) { return _mm_cmpneq_ps(a, b); }

/* Masks. */
static inline vm4 vm4_and(vm4 a, vm4 b) { return _mm_and_ps(a, b); }
static inline vm4 vm4_or(vm4 a, vm4 b) { return _mm_or_ps(a, b); }
static inline vm4 vm4_xor(vm4 a, vm4 b) { return _mm_xor_ps(a, b); }
static inline vm4 vm4_andnot(vm4 a, vm4 b) { return _mm_andnot_ps(b, a); }
static inline int vm4_movemask(vm4 a) { return _mm_movemask_ps(a); }
static inline int vm4_any(vm4 a) { return _mm_movemask_ps(a) != 0; }
static inline int vm4_all(vm4 a) { return _mm_movemask_ps(a) == 15; }

static inline vf4 vf4_select(vm4 m, vf4 a, vf4 b)
{
#if GLINT_SIMD_SSE41
	return _mm_blendv_ps(b, a, m);
#else
	return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));
#endif
}
static inline vi4 vi4_select(vm4 m, vi4 a, vi4 b)
{
	__m128i mi = _mm_castps_si128(m);
#if GLINT_SIMD_SSE41
	return _mm_blendv_epi8(b, a, mi);
#else
	return _mm_or_si128(_mm_and_si128(mi, a), _mm_andnot_si128(mi, b));
#endif
}

/* Integers. */
static inline vi4 vi4_add(vi4 a, vi4 b) { return _mm_add_epi32(a, b); }
static inline vi4 vi4_sub(vi4 a, vi4 b) { return _mm_sub_epi32(a, b); }
static inline vi4 vi4_mul(vi4 a, vi4 b)
{
#if GLINT_SIMD_SSE41
	return _mm_mullo_epi32(a, b);
#else
	/* pmuludq multiplies lanes 0 and 2; shift to get 1 and 3, keep low halves. */
	__m128i even = _mm_mul_epu32(a, b);
	__m128i odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), _mm_srli_epi64(b, 32));
	even = _mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0));
	odd = _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0));
	return _mm_unpacklo_epi32(even, odd);
#endif
}
static inline vi4 vi4_and(vi4 a, vi4 b) { return _mm_and_si128(a, b); }
static inline vi4 vi4_or(vi4 a, vi4 b) { return _mm_or_si128(a, b); }
static inline vi4 vi4_xor(vi4 a, vi4 b) { return _mm_xor_si128(a, b); }
static inline vi4 vi4_andnot(vi4 a, vi4 b) { return _mm_andnot_si128(b, a); }
static inline vi4 vi4_sll(vi4 a, int n) { return _mm_sll_epi32(a, _mm_cvtsi32_si128(n)); }
static inline vi4 vi4_srl(vi4 a, int n) { return _mm_srl_epi32(a, _mm_cvtsi32_si128(n)); }
static inline vi4 vi4_sra(vi4 a, int n) { return _mm_sra_epi32(a, _mm_cvtsi32_si128(n)); }
static inline vm4 vi4_eq(vi4 a, vi4 b) { return _mm_castsi128_ps(_mm_cmpeq_epi32(a, b)); }
static inline vm4 vi4_lt(vi4 a, vi4 b) { return _mm_castsi128_ps(_mm_cmplt_epi32(a, b)); }
static inline vm4 vi4_gt(vi4 a, vi4 b) { return _mm_castsi128_ps(_mm_cmpgt_epi32(a, b)); }
static inline vi4 vi4_min(vi4 a, vi4 b)
{
#if GLINT_SIMD_SSE41
	return _mm_min_epi32(a, b);
#else
	return vi4_select(vi4_lt(a, b), a, b);
#endif
}
static inline vi4 vi4_max(vi4 a, vi4 b)
{
#if GLINT_SIMD_SSE41
	return _mm_max_epi32(a, b);
#else
	return vi4_select(vi4_gt(a, b), a, b);
#endif
}

/* Conversions and reinterpretation. cvtps2dq rounds with MXCSR, which glint
 * never changes from round-to-nearest-even. */
static inline vf4 vf4_from_vi4(vi4 a) { return _mm_cvtepi32_ps(a); }
static inline vi4 vi4_from_vf4_trunc(vf4 a) { return _mm_cvttps_epi32(a); }
static inline vi4 vi4_from_vf4_round(vf4 a) { return _mm_cvtps_epi32(a); }
static inline vi4 vf4_as_vi4(vf4 a) { return _mm_castps_si128(a); }
static inline vf4 vi4_as_vf4(vi4 a) { return _mm_castsi128_ps(a); }
static inline vi4 vm4_as_vi4(vm4 a) { return _mm_castps_si128(a); }
static inline vm4 vi4_as_vm4(vi4 a) { return _mm_castsi128_ps(a); }

/* Lanes (constant indices; pshufd keeps the argument evaluated once). */
#define vi4_shuffle(a, i0, i1, i2, i3) _mm_shuffle_epi32((a), _MM_SHUFFLE((i3), (i2), (i1), (i0)))
#define vf4_shuffle(a, i0, i1, i2, i3) \
	_mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(a), _MM_SHUFFLE((i3), (i2), (i1), (i0))))
#define vf4_bcast(a, i) vf4_shuffle((a), (i), (i), (i), (i))
#define vi4_bcast(a, i) vi4_shuffle((a), (i), (i), (i), (i))
#define vf4_get(a, i) _mm_cvtss_f32(vf4_bcast((a), (i)))
#define vi4_get(a, i) _mm_cvtsi128_si32(vi4_bcast((a), (i)))
static inline float vf4_x(vf4 a) { return _mm_cvtss_f32(a); }

static inline void vf4_transpose(vf4 *r0, vf4 *r1, vf4 *r2, vf4 *r3)
{
	__m128 t0 = _mm_unpacklo_ps(*r0, *r1);   /* 00 10 01 11 */
	__m128 t1 = _mm_unpacklo_ps(*r2, *r3);   /* 20 30 21 31 */
	__m128 t2 = _mm_unpackhi_ps(*r0, *r1);   /* 02 12 03 13 */
	__m128 t3 = _mm_unpackhi_ps(*r2, *r3);   /* 22 32 23 33 */
	*r0 = _mm_movelh_ps(t0, t1);
	*r1 = _mm_movehl_ps(t1, t0);
	*r2 = _mm_movelh_ps(t2, t3);
	*r3 = _mm_movehl_ps(t3, t2);
}

#endif
