/* simd_scalar.h - the portable backend of simd.h: plain C over 4-element
 * arrays. It always builds and is the executable statement of the contract
 * in simd.h (the SSE and NEON backends must give these bits). Include
 * simd.h, not this file. */
#ifndef GLINT_SIMD_SCALAR_H
#define GLINT_SIMD_SCALAR_H

#ifndef GLINT_SIMD_H
#error "include simd/simd.h, not simd_scalar.h"
#endif

#include <math.h>

typedef struct { float f[4]; } vf4;
typedef struct { int32_t i[4]; } vi4;
typedef struct { uint32_t m[4]; } vm4;

#define GLINT_SC_LOOP for (int k_ = 0; k_ < 4; k_++)

static inline uint32_t simd_sc_fbits(float x) { uint32_t u; memcpy(&u, &x, 4); return u; }
static inline float simd_sc_bitsf(uint32_t u) { float x; memcpy(&x, &u, 4); return x; }
/* Two's complement wrap without implementation-defined conversions. */
static inline int32_t simd_sc_wrap(uint32_t u)
{
	return u <= 0x7fffffffu ? (int32_t)u : (int32_t)(u - 0x80000000u) - 0x7fffffff - 1;
}

/* Loads and stores. */
static inline vf4 vf4_loadu(const float *p) { vf4 r; memcpy(r.f, p, 16); return r; }
static inline vf4 vf4_load(const float *p) { return vf4_loadu(p); }
static inline void vf4_storeu(float *p, vf4 a) { memcpy(p, a.f, 16); }
static inline void vf4_store(float *p, vf4 a) { vf4_storeu(p, a); }
static inline vi4 vi4_loadu(const int32_t *p) { vi4 r; memcpy(r.i, p, 16); return r; }
static inline vi4 vi4_load(const int32_t *p) { return vi4_loadu(p); }
static inline void vi4_storeu(int32_t *p, vi4 a) { memcpy(p, a.i, 16); }
static inline void vi4_store(int32_t *p, vi4 a) { vi4_storeu(p, a); }
static inline vi4 vi4_load_u8(const uint8_t *p) { vi4 r; GLINT_SC_LOOP r.i[k_] = p[k_]; return r; }

/* Construction. */
static inline vf4 vf4_set1(float x) { vf4 r; GLINT_SC_LOOP r.f[k_] = x; return r; }
static inline vf4 vf4_setr(float a, float b, float c, float d) { vf4 r = { { a, b, c, d } }; return r; }
static inline vf4 vf4_zero(void) { return vf4_set1(0.0f); }
static inline vi4 vi4_set1(int32_t x) { vi4 r; GLINT_SC_LOOP r.i[k_] = x; return r; }
static inline vi4 vi4_setr(int32_t a, int32_t b, int32_t c, int32_t d) { vi4 r = { { a, b, c, d } }; return r; }
static inline vi4 vi4_zero(void) { return vi4_set1(0); }
static inline vm4 vm4_true(void) { vm4 r; GLINT_SC_LOOP r.m[k_] = 0xffffffffu; return r; }
static inline vm4 vm4_false(void) { vm4 r; GLINT_SC_LOOP r.m[k_] = 0; return r; }
static inline vm4 vm4_from_bits(int bits)
{
	vm4 r;
	GLINT_SC_LOOP r.m[k_] = ((unsigned)bits >> k_) & 1u ? 0xffffffffu : 0u;
	return r;
}

/* Arithmetic: madd is a product rounded to float, then the sum (the tree
 * builds with -ffp-contract=off, so the compiler does not fuse these). */
static inline vf4 vf4_add(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] + b.f[k_]; return a; }
static inline vf4 vf4_sub(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] - b.f[k_]; return a; }
static inline vf4 vf4_mul(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] * b.f[k_]; return a; }
static inline vf4 vf4_div(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] / b.f[k_]; return a; }
static inline vf4 vf4_madd(vf4 a, vf4 b, vf4 c)
{
	GLINT_SC_LOOP {
		float p = a.f[k_] * b.f[k_];
		a.f[k_] = p + c.f[k_];
	}
	return a;
}
static inline vf4 vf4_min(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] < b.f[k_] ? a.f[k_] : b.f[k_]; return a; }
static inline vf4 vf4_max(vf4 a, vf4 b) { GLINT_SC_LOOP a.f[k_] = a.f[k_] > b.f[k_] ? a.f[k_] : b.f[k_]; return a; }
static inline vf4 vf4_sqrt(vf4 a) { GLINT_SC_LOOP a.f[k_] = sqrtf(a.f[k_]); return a; }
static inline vf4 vf4_abs(vf4 a) { GLINT_SC_LOOP a.f[k_] = simd_sc_bitsf(simd_sc_fbits(a.f[k_]) & 0x7fffffffu); return a; }
static inline vf4 vf4_neg(vf4 a) { GLINT_SC_LOOP a.f[k_] = simd_sc_bitsf(simd_sc_fbits(a.f[k_]) ^ 0x80000000u); return a; }
/* The portable "fast" forms are exact: the contract only bounds their error. */
static inline vf4 vf4_rcp_fast(vf4 a) { GLINT_SC_LOOP a.f[k_] = 1.0f / a.f[k_]; return a; }
static inline vf4 vf4_rsqrt_fast(vf4 a) { GLINT_SC_LOOP a.f[k_] = 1.0f / sqrtf(a.f[k_]); return a; }

/* Compares. */
#define GLINT_SC_CMP(name, op)                                                       \
	static inline vm4 name(vf4 a, vf4 b)                                          \
	{                                                                             \
		vm4 r;                                                                \
		GLINT_SC_LOOP r.m[k_] = (a.f[k_] op b.f[k_]) ? 0xffffffffu : 0u;      \
		return r;                                                             \
	}
GLINT_SC_CMP(vf4_lt, <)
GLINT_SC_CMP(vf4_le, <=)
GLINT_SC_CMP(vf4_gt, >)
GLINT_SC_CMP(vf4_ge, >=)
GLINT_SC_CMP(vf4_eq, ==)
GLINT_SC_CMP(vf4_ne, !=)
#undef GLINT_SC_CMP

/* Masks. */
static inline vm4 vm4_and(vm4 a, vm4 b) { GLINT_SC_LOOP a.m[k_] &= b.m[k_]; return a; }
static inline vm4 vm4_or(vm4 a, vm4 b) { GLINT_SC_LOOP a.m[k_] |= b.m[k_]; return a; }
static inline vm4 vm4_xor(vm4 a, vm4 b) { GLINT_SC_LOOP a.m[k_] ^= b.m[k_]; return a; }
static inline vm4 vm4_andnot(vm4 a, vm4 b) { GLINT_SC_LOOP a.m[k_] &= ~b.m[k_]; return a; }
static inline int vm4_movemask(vm4 a)
{
	int r = 0;
	GLINT_SC_LOOP r |= (int)(a.m[k_] >> 31) << k_;
	return r;
}
static inline int vm4_any(vm4 a) { return vm4_movemask(a) != 0; }
static inline int vm4_all(vm4 a) { return vm4_movemask(a) == 15; }

static inline vf4 vf4_select(vm4 m, vf4 a, vf4 b)
{
	vf4 r;
	GLINT_SC_LOOP r.f[k_] = simd_sc_bitsf((simd_sc_fbits(a.f[k_]) & m.m[k_]) | (simd_sc_fbits(b.f[k_]) & ~m.m[k_]));
	return r;
}
static inline vi4 vi4_select(vm4 m, vi4 a, vi4 b)
{
	vi4 r;
	GLINT_SC_LOOP r.i[k_] = simd_sc_wrap(((uint32_t)a.i[k_] & m.m[k_]) | ((uint32_t)b.i[k_] & ~m.m[k_]));
	return r;
}

/* Integers (wrapping arithmetic through uint32_t). */
#define GLINT_SC_IOP(name, expr)                                                     \
	static inline vi4 name(vi4 a, vi4 b)                                          \
	{                                                                             \
		GLINT_SC_LOOP {                                                       \
			uint32_t x = (uint32_t)a.i[k_], y = (uint32_t)b.i[k_];        \
			a.i[k_] = simd_sc_wrap(expr);                                 \
		}                                                                     \
		return a;                                                             \
	}
GLINT_SC_IOP(vi4_add, x + y)
GLINT_SC_IOP(vi4_sub, x - y)
GLINT_SC_IOP(vi4_mul, x * y)
GLINT_SC_IOP(vi4_and, x & y)
GLINT_SC_IOP(vi4_or, x | y)
GLINT_SC_IOP(vi4_xor, x ^ y)
GLINT_SC_IOP(vi4_andnot, x & ~y)
#undef GLINT_SC_IOP
static inline vi4 vi4_sll(vi4 a, int n) { GLINT_SC_LOOP a.i[k_] = simd_sc_wrap((uint32_t)a.i[k_] << n); return a; }
static inline vi4 vi4_srl(vi4 a, int n) { GLINT_SC_LOOP a.i[k_] = simd_sc_wrap((uint32_t)a.i[k_] >> n); return a; }
static inline vi4 vi4_sra(vi4 a, int n)
{
	GLINT_SC_LOOP {
		uint32_t u = (uint32_t)a.i[k_];
		uint32_t fill = (u >> 31) && n ? ~(0xffffffffu >> n) : 0u;
		a.i[k_] = simd_sc_wrap((u >> n) | fill);
	}
	return a;
}
#define GLINT_SC_ICMP(name, op)                                                      \
	static inline vm4 name(vi4 a, vi4 b)                                          \
	{                                                                             \
		vm4 r;                                                                \
		GLINT_SC_LOOP r.m[k_] = (a.i[k_] op b.i[k_]) ? 0xffffffffu : 0u;      \
		return r;                                                             \
	}
GLINT_SC_ICMP(vi4_eq, ==)
GLINT_SC_ICMP(vi4_lt, <)
GLINT_SC_ICMP(vi4_gt, >)
#undef GLINT_SC_ICMP
static inline vi4 vi4_min(vi4 a, vi4 b) { GLINT_SC_LOOP a.i[k_] = a.i[k_] < b.i[k_] ? a.i[k_] : b.i[k_]; return a; }
static inline vi4 vi4_max(vi4 a, vi4 b) { GLINT_SC_LOOP a.i[k_] = a.i[k_] > b.i[k_] ? a.i[k_] : b.i[k_]; return a; }

/* Conversions and reinterpretation. */
static inline vf4 vf4_from_vi4(vi4 a) { vf4 r; GLINT_SC_LOOP r.f[k_] = (float)a.i[k_]; return r; }
static inline vi4 vi4_from_vf4_trunc(vf4 a) { vi4 r; GLINT_SC_LOOP r.i[k_] = (int32_t)a.f[k_]; return r; }
static inline vi4 vi4_from_vf4_round(vf4 a) { vi4 r; GLINT_SC_LOOP r.i[k_] = (int32_t)rintf(a.f[k_]); return r; }
static inline vi4 vf4_as_vi4(vf4 a) { vi4 r; memcpy(r.i, a.f, 16); return r; }
static inline vf4 vi4_as_vf4(vi4 a) { vf4 r; memcpy(r.f, a.i, 16); return r; }
static inline vi4 vm4_as_vi4(vm4 a) { vi4 r; memcpy(r.i, a.m, 16); return r; }
static inline vm4 vi4_as_vm4(vi4 a) { vm4 r; memcpy(r.m, a.i, 16); return r; }

/* Lanes. */
static inline vf4 simd_sc_shuf(vf4 a, int i0, int i1, int i2, int i3) { return vf4_setr(a.f[i0], a.f[i1], a.f[i2], a.f[i3]); }
static inline vi4 simd_sc_ishuf(vi4 a, int i0, int i1, int i2, int i3) { return vi4_setr(a.i[i0], a.i[i1], a.i[i2], a.i[i3]); }
#define vf4_shuffle(a, i0, i1, i2, i3) simd_sc_shuf((a), (i0), (i1), (i2), (i3))
#define vi4_shuffle(a, i0, i1, i2, i3) simd_sc_ishuf((a), (i0), (i1), (i2), (i3))
#define vf4_bcast(a, L) vf4_set1((a).f[(L)])
#define vi4_bcast(a, L) vi4_set1((a).i[(L)])
#define vf4_get(a, L) ((a).f[(L)])
#define vi4_get(a, L) ((a).i[(L)])
static inline float vf4_x(vf4 a) { return a.f[0]; }

static inline void vf4_transpose(vf4 *r0, vf4 *r1, vf4 *r2, vf4 *r3)
{
	vf4 *r[4] = { r0, r1, r2, r3 };
	float m[4][4];
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 4; j++)
			m[j][i] = r[i]->f[j];
	for (int i = 0; i < 4; i++)
		memcpy(r[i]->f, m[i], 16);
}

#undef GLINT_SC_LOOP
#endif
