/* simd_avx2.h - the 8-wide part of simd.h on AVX2 (one 256-bit register per
 * vf8); the 4-wide part stays simd_sse.h, VEX-encoded under -mavx2. The API
 * and its contract are those of simd8.h, bit for bit: vminps/vmaxps keep
 * SSE's NaN rule, blendv looks at the sign bit of a proper mask. FMA only
 * in the *_fast fused ops (madd stays a multiply then an add, see simd.h). */
#ifndef GLINT_SIMD_AVX2_H
#define GLINT_SIMD_AVX2_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd_avx2.h"
#endif

#include <immintrin.h>

typedef __m256 vf8;
typedef __m256i vi8;
typedef __m256 vm8;

static inline vf8 vf8_from4(vf4 lo, vf4 hi) { return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1); }
static inline vf4 vf8_lo(vf8 a) { return _mm256_castps256_ps128(a); }
static inline vf4 vf8_hi(vf8 a) { return _mm256_extractf128_ps(a, 1); }
static inline vf8 vf8_set1(float x) { return _mm256_set1_ps(x); }
static inline vf8 vf8_loadu(const float *p) { return _mm256_loadu_ps(p); }
static inline void vf8_storeu(float *p, vf8 a) { _mm256_storeu_ps(p, a); }
#define vf8_splat4(a, I) ((I) == 0 ? _mm256_broadcastss_ps(a) \
	: _mm256_permutevar8x32_ps(_mm256_castps128_ps256(a), _mm256_set1_epi32(I)))

static inline vf8 vf8_add(vf8 a, vf8 b) { return _mm256_add_ps(a, b); }
static inline vf8 vf8_sub(vf8 a, vf8 b) { return _mm256_sub_ps(a, b); }
static inline vf8 vf8_mul(vf8 a, vf8 b) { return _mm256_mul_ps(a, b); }
static inline vf8 vf8_div(vf8 a, vf8 b) { return _mm256_div_ps(a, b); }
static inline vf8 vf8_min(vf8 a, vf8 b) { return _mm256_min_ps(a, b); }
static inline vf8 vf8_max(vf8 a, vf8 b) { return _mm256_max_ps(a, b); }
#if GLINT_SIMD_FUSED
static inline vf8 vf8_fmadd_fast(vf8 a, vf8 b, vf8 c) { return _mm256_fmadd_ps(a, b, c); }
static inline vf8 vf8_fmsub_fast(vf8 a, vf8 b, vf8 c) { return _mm256_fmsub_ps(a, b, c); }
#else
static inline vf8 vf8_fmadd_fast(vf8 a, vf8 b, vf8 c) { return _mm256_add_ps(_mm256_mul_ps(a, b), c); }
static inline vf8 vf8_fmsub_fast(vf8 a, vf8 b, vf8 c) { return _mm256_sub_ps(_mm256_mul_ps(a, b), c); }
#endif

static inline vm8 vf8_lt(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
static inline vm8 vf8_le(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
static inline vm8 vf8_gt(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
static inline vm8 vf8_ge(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
static inline vm8 vf8_eq(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
static inline vm8 vf8_ne(vf8 a, vf8 b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }

static inline vf8 vf8_select(vm8 m, vf8 a, vf8 b) { return _mm256_blendv_ps(b, a, m); }
static inline vm8 vf8_signmask(vf8 a) { return _mm256_castsi256_ps(_mm256_srai_epi32(_mm256_castps_si256(a), 31)); }

static inline vm8 vm8_and(vm8 a, vm8 b) { return _mm256_and_ps(a, b); }
static inline vm8 vm8_or(vm8 a, vm8 b) { return _mm256_or_ps(a, b); }
static inline vm8 vm8_andnot(vm8 a, vm8 b) { return _mm256_andnot_ps(b, a); }
static inline int vm8_movemask(vm8 a) { return _mm256_movemask_ps(a); }
static inline vm8 vm8_from_bits(int b)
{
	__m256i sel = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
	return _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(b), sel), sel));
}

static inline vi8 vi8_set1(int32_t x) { return _mm256_set1_epi32(x); }
static inline vi8 vi8_select(vm8 m, vi8 a, vi8 b)
{
	return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(b), _mm256_castsi256_ps(a), m));
}
static inline vm8 vi8_lt(vi8 a, vi8 b) { return _mm256_castsi256_ps(_mm256_cmpgt_epi32(b, a)); }
static inline void vi8_storeu(int32_t *p, vi8 a) { _mm256_storeu_si256((__m256i *)(void *)p, a); }
static inline vi8 vi8_loadu(const int32_t *p) { return _mm256_loadu_si256((const __m256i *)(const void *)p); }

/* One byte shuffle (pshufb) of the 8 values: the lane list of each 4-bit half
 * of the mask from a 16-entry table (byte j = the j-th set lane), the high
 * half's list shifted past the low half's count, then widened to the byte
 * pairs of 16-bit lanes (2i, 2i + 1). */
static inline int u16x8_compact(const uint16_t *src, int mask, uint16_t *dst)
{
	static const uint32_t lanes4[16] = {
		0x00000000, 0x00000000, 0x00000001, 0x00000100, 0x00000002, 0x00000200, 0x00000201, 0x00020100,
		0x00000003, 0x00000300, 0x00000301, 0x00030100, 0x00000302, 0x00030200, 0x00030201, 0x03020100 };
	static const uint8_t count4[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
	unsigned lo = (unsigned)mask & 15u, hi = ((unsigned)mask >> 4) & 15u;
	uint64_t idx = lanes4[lo] | (uint64_t)(lanes4[hi] + 0x04040404u) << (8 * count4[lo]);
	__m128i x = _mm_cvtepu8_epi16(_mm_loadl_epi64((const __m128i *)(const void *)&idx));
	__m128i sh = _mm_add_epi16(_mm_mullo_epi16(x, _mm_set1_epi16(0x0202)), _mm_set1_epi16(0x0100));
	__m128i v = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(const void *)src), sh);
	_mm_storeu_si128((__m128i *)(void *)dst, v);
	return count4[lo] + count4[hi];
}

#endif
