/* simd_neon.h - the NEON backend of simd.h for aarch64 (A64) and armv7-a
 * (A32, -mfpu=neon). Include simd.h, not this file; the contract is there.
 *
 * Where NEON's own instruction has other semantics than the contract, it is
 * emulated: min/max are compare + select (vminq/vmaxq propagate NaN and order
 * -0 below +0, SSE's minps does neither); armv7 has no vector divide or
 * square root, so those run lane by lane on the VFP (correctly rounded).
 *
 * armv7 and GCC: without -ffast-math, GCC (12 here) lowers the float
 * ordered compares (vcltq/vcleq/vcgtq/vcgeq_f32) and vnegq_f32 to four VFP
 * operations through the stack (about 40 instructions for one compare,
 * objdump), because the NEON forms flush denormals. The contract already
 * allows that flush on armv7 (simd.h), so the armv7 paths below emit the
 * NEON instruction themselves (inline asm; vneg as a sign-bit XOR, which
 * is exact), and broadcast a lane with vdup instead of GCC's vtbl. */
#ifndef GLINT_SIMD_NEON_H
#define GLINT_SIMD_NEON_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd_neon.h"
#endif

#include <arm_neon.h>

typedef float32x4_t vf4;
typedef int32x4_t vi4;
typedef uint32x4_t vm4;

/* Loads and stores (vld1q has no alignment requirement). */
static inline vf4 vf4_load(const float *p) { return vld1q_f32(p); }
static inline vf4 vf4_loadu(const float *p) { return vld1q_f32(p); }
static inline void vf4_store(float *p, vf4 a) { vst1q_f32(p, a); }
static inline void vf4_storeu(float *p, vf4 a) { vst1q_f32(p, a); }
static inline vi4 vi4_load(const int32_t *p) { return vld1q_s32(p); }
static inline vi4 vi4_loadu(const int32_t *p) { return vld1q_s32(p); }
static inline void vi4_store(int32_t *p, vi4 a) { vst1q_s32(p, a); }
static inline void vi4_storeu(int32_t *p, vi4 a) { vst1q_s32(p, a); }
static inline vi4 vi4_load_u8(const uint8_t *p)
{
	uint32_t w;
	memcpy(&w, p, 4);
	uint16x8_t h = vmovl_u8(vreinterpret_u8_u32(vdup_n_u32(w)));
	return vreinterpretq_s32_u32(vmovl_u16(vget_low_u16(h)));
}

/* Construction. */
static inline vf4 vf4_set1(float x) { return vdupq_n_f32(x); }
static inline vf4 vf4_setr(float a, float b, float c, float d)
{
	float t[4] = { a, b, c, d };
	return vld1q_f32(t);
}
static inline vf4 vf4_zero(void) { return vdupq_n_f32(0.0f); }
static inline vi4 vi4_set1(int32_t x) { return vdupq_n_s32(x); }
static inline vi4 vi4_setr(int32_t a, int32_t b, int32_t c, int32_t d)
{
	int32_t t[4] = { a, b, c, d };
	return vld1q_s32(t);
}
static inline vi4 vi4_zero(void) { return vdupq_n_s32(0); }
static inline vm4 vm4_true(void) { return vdupq_n_u32(0xffffffffu); }
static inline vm4 vm4_false(void) { return vdupq_n_u32(0); }
static inline vm4 vm4_from_bits(int bits)
{
	static const uint32_t sel[4] = { 1, 2, 4, 8 };
	uint32x4_t s = vld1q_u32(sel);
	return vtstq_u32(vdupq_n_u32((uint32_t)bits), s);
}

/* Arithmetic. madd is a multiply then an add (two roundings), never vfmaq. */
static inline vf4 vf4_add(vf4 a, vf4 b) { return vaddq_f32(a, b); }
static inline vf4 vf4_sub(vf4 a, vf4 b) { return vsubq_f32(a, b); }
static inline vf4 vf4_mul(vf4 a, vf4 b) { return vmulq_f32(a, b); }
static inline vf4 vf4_madd(vf4 a, vf4 b, vf4 c) { return vaddq_f32(vmulq_f32(a, b), c); }
#if GLINT_SIMD_FUSED   /* aarch64; armv7 takes simd.h's madd / msub */
/* vfmaq_f32(c, a, b) = c + a*b, one rounding; -c + a*b the same way */
static inline vf4 vf4_fmadd_fast(vf4 a, vf4 b, vf4 c) { return vfmaq_f32(c, a, b); }
static inline vf4 vf4_fmsub_fast(vf4 a, vf4 b, vf4 c) { return vfmaq_f32(vnegq_f32(c), a, b); }
#endif
#if defined(__aarch64__)
static inline vf4 vf4_div(vf4 a, vf4 b) { return vdivq_f32(a, b); }
static inline vf4 vf4_sqrt(vf4 a) { return vsqrtq_f32(a); }
#else
/* No vector divide / sqrt on armv7: the VFP's scalar vdiv / vsqrt, which
 * are correctly rounded (and keep denormals: the VFP honours the FPSCR,
 * whose flush bit Linux leaves off), on the four S registers that alias a
 * Q register. Through C (a loop over a stored copy, or lane get/set) GCC
 * 12 spent 5 instructions a lane moving each through a core register or the
 * stack; here the lanes stay in place: the operands are pinned to q0 / q1
 * (s0-s3, s4-s7), which costs at most a move or two around the asm. */
static inline vf4 vf4_div(vf4 a, vf4 b)
{
	register vf4 x __asm__("q0") = a;
	register vf4 y __asm__("q1") = b;
	__asm__("vdiv.f32 s0, s0, s4\n\tvdiv.f32 s1, s1, s5\n\t"
		"vdiv.f32 s2, s2, s6\n\tvdiv.f32 s3, s3, s7" : "+w"(x) : "w"(y));
	return x;
}
static inline vf4 vf4_sqrt(vf4 a)
{
	register vf4 x __asm__("q0") = a;
	__asm__("vsqrt.f32 s0, s0\n\tvsqrt.f32 s1, s1\n\tvsqrt.f32 s2, s2\n\tvsqrt.f32 s3, s3" : "+w"(x));
	return x;
}
#endif
#if defined(__aarch64__)
static inline vm4 neon_cgt(vf4 a, vf4 b) { return vcgtq_f32(a, b); }
static inline vm4 neon_cge(vf4 a, vf4 b) { return vcgeq_f32(a, b); }
static inline vf4 vf4_neg(vf4 a) { return vnegq_f32(a); }
#else
/* a > b, a >= b per lane: one vcgt / vcge (see the top of the file). */
static inline vm4 neon_cgt(vf4 a, vf4 b)
{
	vm4 r;
	__asm__("vcgt.f32 %q0, %q1, %q2" : "=w"(r) : "w"(a), "w"(b));
	return r;
}
static inline vm4 neon_cge(vf4 a, vf4 b)
{
	vm4 r;
	__asm__("vcge.f32 %q0, %q1, %q2" : "=w"(r) : "w"(a), "w"(b));
	return r;
}
static inline vf4 vf4_neg(vf4 a)
{
	return vreinterpretq_f32_u32(veorq_u32(vreinterpretq_u32_f32(a), vdupq_n_u32(0x80000000u)));
}
#endif
/* SSE semantics: a < b ? a : b (b on NaN and on equal zeros). */
static inline vf4 vf4_min(vf4 a, vf4 b) { return vbslq_f32(neon_cgt(b, a), a, b); }
static inline vf4 vf4_max(vf4 a, vf4 b) { return vbslq_f32(neon_cgt(a, b), a, b); }
static inline vf4 vf4_abs(vf4 a) { return vabsq_f32(a); }
/* vrecpe has about 8 bits; two Newton steps (vrecps = 2 - a x) give ~22. */
static inline vf4 vf4_rcp_fast(vf4 a)
{
	vf4 x = vrecpeq_f32(a);
	x = vmulq_f32(x, vrecpsq_f32(a, x));
	return vmulq_f32(x, vrecpsq_f32(a, x));
}
/* vrsqrte, then two steps with vrsqrts = (3 - a y^2) / 2. */
static inline vf4 vf4_rsqrt_fast(vf4 a)
{
	vf4 y = vrsqrteq_f32(a);
	y = vmulq_f32(y, vrsqrtsq_f32(vmulq_f32(a, y), y));
	return vmulq_f32(y, vrsqrtsq_f32(vmulq_f32(a, y), y));
}

/* Compares (IEEE; ne is the complement of eq, so true on NaN). */
static inline vm4 vf4_lt(vf4 a, vf4 b) { return neon_cgt(b, a); }
static inline vm4 vf4_le(vf4 a, vf4 b) { return neon_cge(b, a); }
static inline vm4 vf4_gt(vf4 a, vf4 b) { return neon_cgt(a, b); }
static inline vm4 vf4_ge(vf4 a, vf4 b) { return neon_cge(a, b); }
static inline vm4 vf4_eq(vf4 a, vf4 b) { return vceqq_f32(a, b); }
static inline vm4 vf4_ne(vf4 a, vf4 b) { return vmvnq_u32(vceqq_f32(a, b)); }

/* Masks. */
static inline vm4 vm4_and(vm4 a, vm4 b) { return vandq_u32(a, b); }
static inline vm4 vm4_or(vm4 a, vm4 b) { return vorrq_u32(a, b); }
static inline vm4 vm4_xor(vm4 a, vm4 b) { return veorq_u32(a, b); }
static inline vm4 vm4_andnot(vm4 a, vm4 b) { return vbicq_u32(a, b); }
static inline int vm4_movemask(vm4 a)
{
	static const uint32_t sel[4] = { 1, 2, 4, 8 };
	uint32x4_t b = vandq_u32(a, vld1q_u32(sel));
#if defined(__aarch64__)
	return (int)vaddvq_u32(b);
#else
	uint32x2_t s = vorr_u32(vget_low_u32(b), vget_high_u32(b));
	s = vpadd_u32(s, s);
	return (int)vget_lane_u32(s, 0);
#endif
}
static inline int vm4_any(vm4 a)
{
#if defined(__aarch64__)
	return vmaxvq_u32(a) != 0;
#else
	uint32x2_t s = vorr_u32(vget_low_u32(a), vget_high_u32(a));
	s = vpmax_u32(s, s);
	return vget_lane_u32(s, 0) != 0;
#endif
}
static inline int vm4_all(vm4 a)
{
#if defined(__aarch64__)
	return vminvq_u32(a) != 0;
#else
	uint32x2_t s = vand_u32(vget_low_u32(a), vget_high_u32(a));
	s = vpmin_u32(s, s);
	return vget_lane_u32(s, 0) != 0;
#endif
}

static inline vf4 vf4_select(vm4 m, vf4 a, vf4 b) { return vbslq_f32(m, a, b); }
static inline vi4 vi4_select(vm4 m, vi4 a, vi4 b) { return vbslq_s32(m, a, b); }

/* Integers. vshlq by a register count: negative counts shift right. */
static inline vi4 vi4_add(vi4 a, vi4 b) { return vaddq_s32(a, b); }
static inline vi4 vi4_sub(vi4 a, vi4 b) { return vsubq_s32(a, b); }
static inline vi4 vi4_mul(vi4 a, vi4 b) { return vmulq_s32(a, b); }
static inline vi4 vi4_and(vi4 a, vi4 b) { return vandq_s32(a, b); }
static inline vi4 vi4_or(vi4 a, vi4 b) { return vorrq_s32(a, b); }
static inline vi4 vi4_xor(vi4 a, vi4 b) { return veorq_s32(a, b); }
static inline vi4 vi4_andnot(vi4 a, vi4 b) { return vbicq_s32(a, b); }
static inline vi4 vi4_sll(vi4 a, int n) { return vshlq_s32(a, vdupq_n_s32(n)); }
static inline vi4 vi4_srl(vi4 a, int n)
{
	return vreinterpretq_s32_u32(vshlq_u32(vreinterpretq_u32_s32(a), vdupq_n_s32(-n)));
}
static inline vi4 vi4_sra(vi4 a, int n) { return vshlq_s32(a, vdupq_n_s32(-n)); }
static inline vm4 vi4_eq(vi4 a, vi4 b) { return vceqq_s32(a, b); }
static inline vm4 vi4_lt(vi4 a, vi4 b) { return vcltq_s32(a, b); }
static inline vm4 vi4_gt(vi4 a, vi4 b) { return vcgtq_s32(a, b); }
static inline vi4 vi4_min(vi4 a, vi4 b) { return vminq_s32(a, b); }
static inline vi4 vi4_max(vi4 a, vi4 b) { return vmaxq_s32(a, b); }

/* Conversions and reinterpretation. */
static inline vf4 vf4_from_vi4(vi4 a) { return vcvtq_f32_s32(a); }
static inline vi4 vi4_from_vf4_trunc(vf4 a) { return vcvtq_s32_f32(a); }
#if defined(__aarch64__)
static inline vi4 vi4_from_vf4_round(vf4 a) { return vcvtnq_s32_f32(a); }
#else
/* Adding and subtracting 1.5 * 2^23 rounds to an integer (ties to even) for
 * |x| < 2^22; the conversion is then exact. */
static inline vi4 vi4_from_vf4_round(vf4 a)
{
	vf4 magic = vdupq_n_f32(12582912.0f);
	return vcvtq_s32_f32(vsubq_f32(vaddq_f32(a, magic), magic));
}
#endif
static inline vi4 vf4_as_vi4(vf4 a) { return vreinterpretq_s32_f32(a); }
static inline vf4 vi4_as_vf4(vi4 a) { return vreinterpretq_f32_s32(a); }
static inline vi4 vm4_as_vi4(vm4 a) { return vreinterpretq_s32_u32(a); }
static inline vm4 vi4_as_vm4(vi4 a) { return vreinterpretq_u32_s32(a); }

/* Lanes (constant indices). */
#if defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)
#define vf4_shuffle(a, i0, i1, i2, i3) __builtin_shufflevector((a), (a), (i0), (i1), (i2), (i3))
#define vi4_shuffle(a, i0, i1, i2, i3) __builtin_shufflevector((a), (a), (i0), (i1), (i2), (i3))
#else /* GCC before 12 has only the mask-vector form */
#define vf4_shuffle(a, i0, i1, i2, i3) __builtin_shuffle((a), (int32x4_t){ (i0), (i1), (i2), (i3) })
#define vi4_shuffle(a, i0, i1, i2, i3) __builtin_shuffle((a), (int32x4_t){ (i0), (i1), (i2), (i3) })
#endif
#if defined(__aarch64__)
#define vf4_bcast(a, i) vf4_shuffle((a), (i), (i), (i), (i))
#define vi4_bcast(a, i) vi4_shuffle((a), (i), (i), (i), (i))
#else /* one vdup from a lane of the half that holds lane i */
#define vf4_bcast(a, i) vdupq_lane_f32((i) < 2 ? vget_low_f32(a) : vget_high_f32(a), (i) & 1)
#define vi4_bcast(a, i) vdupq_lane_s32((i) < 2 ? vget_low_s32(a) : vget_high_s32(a), (i) & 1)
#endif
#define vf4_get(a, i) vgetq_lane_f32((a), (i))
#define vi4_get(a, i) vgetq_lane_s32((a), (i))
static inline float vf4_x(vf4 a) { return vgetq_lane_f32(a, 0); }

static inline void vf4_transpose(vf4 *r0, vf4 *r1, vf4 *r2, vf4 *r3)
{
	float32x4x2_t a = vtrnq_f32(*r0, *r1);   /* (00 10 02 12) (01 11 03 13) */
	float32x4x2_t b = vtrnq_f32(*r2, *r3);   /* (20 30 22 32) (21 31 23 33) */
	*r0 = vcombine_f32(vget_low_f32(a.val[0]), vget_low_f32(b.val[0]));
	*r1 = vcombine_f32(vget_low_f32(a.val[1]), vget_low_f32(b.val[1]));
	*r2 = vcombine_f32(vget_high_f32(a.val[0]), vget_high_f32(b.val[0]));
	*r3 = vcombine_f32(vget_high_f32(a.val[1]), vget_high_f32(b.val[1]));
}

#endif
