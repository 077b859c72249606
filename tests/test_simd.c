/* test_simd.c - every simd.h operation against a scalar loop over the lanes,
 * on random and special inputs, bit for bit where the contract promises it.
 *
 * The reference is plain C compiled with the tree's flags (-ffp-contract=off),
 * so "bit-exact" means: the same bits the scalar code of the renderer would
 * give. NaN results only have to be NaN (payloads are unspecified). On armv7
 * NEON, whose vector arithmetic flushes denormals, a lane may instead match
 * the reference computed with denormal inputs, intermediates and outputs
 * flushed to zero (the contract in simd.h). */
#include <float.h>
#include <stdint.h>
#include "../simd/simd.h"
#include "t.h"

#if GLINT_SIMD_FTZ
#define FTZ_ALLOWED 1
#else
#define FTZ_ALLOWED 0
#endif

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rnd64(void)
{
	uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
	return z ^ (z >> 31);
}
static uint32_t rnd32(void) { return (uint32_t)(rnd64() >> 32); }
static float rndu(void) { return (float)(rnd64() >> 40) * (1.0f / 16777216.0f); }

static uint32_t fbits(float x) { uint32_t u; memcpy(&u, &x, 4); return u; }
static float bitsf(uint32_t u) { float x; memcpy(&x, &u, 4); return x; }
static int32_t ibits(uint32_t u) { int32_t i; memcpy(&i, &u, 4); return i; }

static int ftz_mode;   /* the reference flushes denormals (armv7 NEON alternative) */
static float F(float x)
{
	if (ftz_mode && x != 0.0f && fabsf(x) < FLT_MIN)
		return bitsf(fbits(x) & 0x80000000u);
	return x;
}

/* A float from a mix of specials, random bit patterns and ordinary values. */
static float gen_float(void)
{
	static const uint32_t special[] = {
		0x00000000u, 0x80000000u, 0x7f800000u, 0xff800000u, 0x7fc00000u, 0xffc00000u,
		0x7fa00001u, 0x00000001u, 0x80000001u, 0x007fffffu, 0x807fffffu, 0x00800000u,
		0x80800000u, 0x7f7fffffu, 0xff7fffffu, 0x3f800000u, 0xbf800000u, 0x3f000000u,
	};
	uint32_t k = rnd32() % 8;
	if (k == 0)
		return bitsf(special[rnd32() % (sizeof special / sizeof special[0])]);
	if (k == 1)
		return bitsf(rnd32());
	if (k == 2) /* small exponents: denormal results of products */
		return bitsf((rnd32() & 0x80ffffffu) | ((uint32_t)(rnd32() % 40) << 23));
	if (k == 3)
		return (float)(int)(rnd32() % 21) - 10.0f;   /* equal values and zeros */
	return (rndu() * 2.0f - 1.0f) * 100.0f;
}

static int same_float(float got, float want)
{
	if (isnan(want))
		return isnan(got);
	return fbits(got) == fbits(want);
}

#define N_ITER 3000

/* --- float ops: a SIMD wrapper and a reference per op --------------------- */

typedef vf4 (*vop3)(vf4, vf4, vf4);
typedef float (*sop3)(float, float, float);

#define OP2(name, vexpr, sexpr)                                                    \
	static vf4 v_##name(vf4 a, vf4 b, vf4 c) { (void)b; (void)c; return vexpr; } \
	static float s_##name(float a, float b, float c) { (void)b; (void)c; return sexpr; }
#define OP3(name, vexpr, sexpr)                                                    \
	static vf4 v_##name(vf4 a, vf4 b, vf4 c) { return vexpr; }                 \
	static float s_##name(float a, float b, float c) { return sexpr; }

OP2(add, vf4_add(a, b), F(F(a) + F(b)))
OP2(sub, vf4_sub(a, b), F(F(a) - F(b)))
OP2(mul, vf4_mul(a, b), F(F(a) * F(b)))
OP2(div, vf4_div(a, b), F(F(a) / F(b)))
OP2(min, vf4_min(a, b), F(a) < F(b) ? a : b)
OP2(max, vf4_max(a, b), F(a) > F(b) ? a : b)
OP3(madd, vf4_madd(a, b, c), F(F(F(a) * F(b)) + F(c)))
OP3(msub, vf4_msub(a, b, c), F(F(F(a) * F(b)) - F(c)))
OP3(nmadd, vf4_nmadd(a, b, c), F(F(c) - F(F(a) * F(b))))
/* the fused ops: one rounding (fmaf) where the build fuses, two elsewhere */
OP3(fmadd_fast, vf4_fmadd_fast(a, b, c), GLINT_SIMD_FUSED ? F(fmaf(F(a), F(b), F(c))) : F(F(F(a) * F(b)) + F(c)))
OP3(fmsub_fast, vf4_fmsub_fast(a, b, c), GLINT_SIMD_FUSED ? F(fmaf(F(a), F(b), -F(c))) : F(F(F(a) * F(b)) - F(c)))
OP2(sqrt, vf4_sqrt(a), F(sqrtf(F(a))))
OP2(rcp, vf4_rcp(a), F(1.0f / F(a)))
OP2(abs, vf4_abs(a), bitsf(fbits(a) & 0x7fffffffu))
OP2(neg, vf4_neg(a), bitsf(fbits(a) ^ 0x80000000u))
/* min's compare sees max's result flushed too (FTZ mode), as vcgt does */
OP3(clamp, vf4_clamp(a, b, c), F(F(a) > F(b) ? a : b) < F(c) ? (F(a) > F(b) ? a : b) : c)

static void check_fop(const char *name, vop3 vf, sop3 sf)
{
	int bad = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[4], b[4], c[4], r[4];
		for (int i = 0; i < 4; i++) {
			a[i] = gen_float(); b[i] = gen_float(); c[i] = gen_float();
		}
		vf4_storeu(r, vf(vf4_loadu(a), vf4_loadu(b), vf4_loadu(c)));
		for (int i = 0; i < 4; i++) {
			ftz_mode = 0;
			float want = sf(a[i], b[i], c[i]);
			int ok = same_float(r[i], want);
			if (!ok && FTZ_ALLOWED) {
				ftz_mode = 1;
				ok = same_float(F(r[i]), F(sf(a[i], b[i], c[i])));
				ftz_mode = 0;
			}
			if (!ok && bad++ < 3)
				printf("  %s(%a, %a, %a) = %a, want %a\n", name, a[i], b[i], c[i], r[i], want);
		}
	}
	T_CHECK(bad == 0, "vf4_%s: %d lanes differ from the scalar reference", name, bad);
}

/* --- compares ---------------------------------------------------------------- */

typedef vm4 (*vcmp)(vf4, vf4);
typedef int (*scmp)(float, float);
#define CMP(name, op)                                                              \
	static vm4 v_##name(vf4 a, vf4 b) { return vf4_##name(a, b); }             \
	static int s_##name(float a, float b) { return F(a) op F(b); }
CMP(lt, <)
CMP(le, <=)
CMP(gt, >)
CMP(ge, >=)
CMP(eq, ==)
CMP(ne, !=)

static void mask_lanes(vm4 m, uint32_t out[4]) { vi4_storeu((int32_t *)(void *)out, vm4_as_vi4(m)); }

static void check_cmp(const char *name, vcmp vf, scmp sf)
{
	int bad = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[4], b[4];
		uint32_t m[4];
		for (int i = 0; i < 4; i++) {
			a[i] = gen_float();
			b[i] = (rnd32() & 3) == 0 ? a[i] : gen_float();
		}
		vm4 vm = vf(vf4_loadu(a), vf4_loadu(b));
		mask_lanes(vm, m);
		int bits = 0;
		for (int i = 0; i < 4; i++) {
			ftz_mode = 0;
			uint32_t want = sf(a[i], b[i]) ? 0xffffffffu : 0u;
			int ok = m[i] == want;
			if (!ok && FTZ_ALLOWED) {
				ftz_mode = 1;
				ok = m[i] == (sf(a[i], b[i]) ? 0xffffffffu : 0u);
				ftz_mode = 0;
			}
			bits |= (m[i] >> 31) << i;
			if (!ok && bad++ < 3)
				printf("  %s(%a, %a) lane = %08x, want %08x\n", name, a[i], b[i], m[i], want);
		}
		if (vm4_movemask(vm) != bits && bad++ < 3)
			printf("  movemask %d != lanes %d\n", vm4_movemask(vm), bits);
	}
	T_CHECK(bad == 0, "vf4_%s: %d lanes differ", name, bad);
}

/* --- masks, select ------------------------------------------------------------ */

static void check_masks(void)
{
	int bad = 0;
	for (int x = 0; x < 16; x++) {
		vm4 a = vm4_from_bits(x);
		uint32_t l[4];
		mask_lanes(a, l);
		for (int i = 0; i < 4; i++)
			bad += l[i] != (((x >> i) & 1) ? 0xffffffffu : 0u);
		bad += vm4_movemask(a) != x;
		bad += vm4_any(a) != (x != 0);
		bad += vm4_all(a) != (x == 15);
		bad += vm4_none(a) != (x == 0);
		bad += vm4_movemask(vm4_not(a)) != (x ^ 15);
		for (int y = 0; y < 16; y++) {
			vm4 b = vm4_from_bits(y);
			bad += vm4_movemask(vm4_and(a, b)) != (x & y);
			bad += vm4_movemask(vm4_or(a, b)) != (x | y);
			bad += vm4_movemask(vm4_xor(a, b)) != (x ^ y);
			bad += vm4_movemask(vm4_andnot(a, b)) != (x & ~y & 15);
			/* the lanes of a combined mask stay proper masks */
			mask_lanes(vm4_andnot(a, b), l);
			for (int i = 0; i < 4; i++)
				bad += l[i] != 0 && l[i] != 0xffffffffu;
		}
	}
	bad += vm4_movemask(vm4_true()) != 15;
	bad += vm4_movemask(vm4_false()) != 0;
	T_CHECK(bad == 0, "vm4 from_bits/and/or/xor/andnot/not/movemask/any/all/none: %d wrong", bad);

	bad = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[4], b[4], r[4];
		int32_t ia[4], ib[4], ir[4];
		int bits = (int)(rnd32() & 15);
		for (int i = 0; i < 4; i++) {
			a[i] = gen_float(); b[i] = gen_float();
			ia[i] = (int32_t)rnd32(); ib[i] = (int32_t)rnd32();
		}
		vm4 m = vm4_from_bits(bits);
		vf4_storeu(r, vf4_select(m, vf4_loadu(a), vf4_loadu(b)));
		vi4_storeu(ir, vi4_select(m, vi4_loadu(ia), vi4_loadu(ib)));
		for (int i = 0; i < 4; i++) {
			int on = (bits >> i) & 1;
			bad += fbits(r[i]) != fbits(on ? a[i] : b[i]);   /* bits, NaNs included */
			bad += ir[i] != (on ? ia[i] : ib[i]);
		}
	}
	T_CHECK(bad == 0, "vf4_select / vi4_select: %d lanes wrong", bad);
}

/* --- integers ----------------------------------------------------------------- */

static int32_t gen_int(void)
{
	static const uint32_t special[] = { 0, 1, 0xffffffffu, 0x7fffffffu, 0x80000000u, 2, 0xfffffffeu };
	uint32_t k = rnd32() % 4;
	if (k == 0)
		return ibits(special[rnd32() % 7]);
	if (k == 1)
		return (int32_t)(rnd32() % 200) - 100;
	return ibits(rnd32());
}

static void check_ints(void)
{
	int bad = 0, badc = 0, bads = 0;
	for (int it = 0; it < N_ITER; it++) {
		int32_t a[4], b[4], r[12][4];
		uint32_t m[3][4];
		for (int i = 0; i < 4; i++) {
			a[i] = gen_int();
			b[i] = (rnd32() & 3) == 0 ? a[i] : gen_int();
		}
		vi4 va = vi4_loadu(a), vb = vi4_loadu(b);
		int n = (int)(rnd32() % 32);
		vi4_storeu(r[0], vi4_add(va, vb));
		vi4_storeu(r[1], vi4_sub(va, vb));
		vi4_storeu(r[2], vi4_mul(va, vb));
		vi4_storeu(r[3], vi4_and(va, vb));
		vi4_storeu(r[4], vi4_or(va, vb));
		vi4_storeu(r[5], vi4_xor(va, vb));
		vi4_storeu(r[6], vi4_andnot(va, vb));
		vi4_storeu(r[7], vi4_min(va, vb));
		vi4_storeu(r[8], vi4_max(va, vb));
		vi4_storeu(r[9], vi4_sll(va, n));
		vi4_storeu(r[10], vi4_srl(va, n));
		vi4_storeu(r[11], vi4_sra(va, n));
		mask_lanes(vi4_eq(va, vb), m[0]);
		mask_lanes(vi4_lt(va, vb), m[1]);
		mask_lanes(vi4_gt(va, vb), m[2]);
		for (int i = 0; i < 4; i++) {
			uint32_t x = (uint32_t)a[i], y = (uint32_t)b[i];
			uint32_t want[9] = { x + y, x - y, x * y, x & y, x | y, x ^ y, x & ~y,
					     (uint32_t)(a[i] < b[i] ? a[i] : b[i]), (uint32_t)(a[i] > b[i] ? a[i] : b[i]) };
			for (int k = 0; k < 9; k++)
				if ((uint32_t)r[k][i] != want[k] && bad++ < 3)
					printf("  int op %d lane %d: %d %d -> %d\n", k, i, a[i], b[i], r[k][i]);
			uint32_t sra = x >> n;
			if ((x >> 31) && n)
				sra |= ~(0xffffffffu >> n);
			bads += (uint32_t)r[9][i] != (x << n);
			bads += (uint32_t)r[10][i] != (x >> n);
			bads += (uint32_t)r[11][i] != sra;
			badc += m[0][i] != (a[i] == b[i] ? 0xffffffffu : 0u);
			badc += m[1][i] != (a[i] < b[i] ? 0xffffffffu : 0u);
			badc += m[2][i] != (a[i] > b[i] ? 0xffffffffu : 0u);
		}
	}
	T_CHECK(bad == 0, "vi4 add/sub/mul/and/or/xor/andnot/min/max: %d lanes wrong", bad);
	T_CHECK(bads == 0, "vi4 sll/srl/sra: %d lanes wrong", bads);
	T_CHECK(badc == 0, "vi4 eq/lt/gt: %d lanes wrong", badc);
}

/* --- conversions -------------------------------------------------------------- */

static void check_convert(void)
{
	int bad_f = 0, bad_t = 0, bad_r = 0, bad_b = 0;
	for (int it = 0; it < N_ITER; it++) {
		int32_t ia[4], it4[4], ir4[4], back[4];
		float fa[4], fr[4], fq[4], fconv[4];
		for (int i = 0; i < 4; i++) {
			ia[i] = gen_int();
			uint32_t k = rnd32() % 4;
			/* |x| < 2^31 for trunc, including exact integers, halves and the edge */
			if (k == 0)
				fa[i] = (float)(int)(rnd32() % 2001 - 1000) * 0.5f;
			else if (k == 1)
				fa[i] = (rnd32() & 1 ? 1.0f : -1.0f) * bitsf(0x4effffffu - (rnd32() % 64));
			else if (k == 2)
				fa[i] = gen_float();
			else
				fa[i] = (rndu() * 2.0f - 1.0f) * 2147483520.0f;
			if (isnan(fa[i]) || !(fabsf(fa[i]) < 2147483648.0f))
				fa[i] = 0.25f;
			/* |x| < 2^22 for round */
			fq[i] = k == 0 ? fa[i] : (rndu() * 2.0f - 1.0f) * 4194303.0f;
			if (k == 2 && fabsf(fa[i]) < 4194304.0f)
				fq[i] = fa[i];
		}
		vf4_storeu(fconv, vf4_from_vi4(vi4_loadu(ia)));
		vi4_storeu(it4, vi4_from_vf4_trunc(vf4_loadu(fa)));
		vi4_storeu(ir4, vi4_from_vf4_round(vf4_loadu(fq)));
		vf4_storeu(fr, vi4_as_vf4(vf4_as_vi4(vf4_loadu(fa))));
		vi4_storeu(back, vm4_as_vi4(vi4_as_vm4(vi4_loadu(ia))));
		for (int i = 0; i < 4; i++) {
			bad_f += fbits(fconv[i]) != fbits((float)ia[i]);
			bad_t += it4[i] != (int32_t)fa[i];
			if (ir4[i] != (int32_t)rintf(fq[i]) && bad_r++ < 3)
				printf("  round(%a) = %d\n", fq[i], ir4[i]);
			bad_b += fbits(fr[i]) != fbits(fa[i]) || back[i] != ia[i];
		}
	}
	/* reinterpretation carries bits exactly */
	vi4 one = vf4_as_vi4(vf4_set1(1.0f));
	bad_b += vi4_get(one, 2) != 0x3f800000;
	T_CHECK(bad_f == 0, "vf4_from_vi4: %d lanes wrong", bad_f);
	T_CHECK(bad_t == 0, "vi4_from_vf4_trunc: %d lanes wrong", bad_t);
	T_CHECK(bad_r == 0, "vi4_from_vf4_round (ties to even): %d lanes wrong", bad_r);
	T_CHECK(bad_b == 0, "reinterpret casts: %d lanes wrong", bad_b);
}

/* --- loads, stores, construction, lanes ---------------------------------------- */

static void check_memory(void)
{
	_Alignas(16) float buf[12];
	_Alignas(16) int32_t ibuf[12];
	_Alignas(16) float out[8];
	_Alignas(16) int32_t iout[8];
	uint8_t bytes[8] = { 0, 1, 127, 128, 200, 255, 7, 9 };
	int bad = 0;
	for (int i = 0; i < 12; i++) {
		buf[i] = gen_float();
		ibuf[i] = gen_int();
	}
	for (int off = 0; off < 4; off++) {
		vf4 u = vf4_loadu(buf + off);
		vi4 iu = vi4_loadu(ibuf + off);
		vf4_storeu(out + off, u);
		vi4_storeu(iout + off, iu);
		for (int i = 0; i < 4; i++)
			bad += fbits(out[off + i]) != fbits(buf[off + i]) || iout[off + i] != ibuf[off + i];
	}
	vf4_store(out, vf4_load(buf + 4));
	vi4_store(iout, vi4_load(ibuf + 8));
	for (int i = 0; i < 4; i++)
		bad += fbits(out[i]) != fbits(buf[4 + i]) || iout[i] != ibuf[8 + i];
	for (int off = 0; off < 4; off++) {
		vi4_storeu(iout, vi4_load_u8(bytes + off));
		for (int i = 0; i < 4; i++)
			bad += iout[i] != bytes[off + i];
	}
	vf4_storeu(out, vf4_setr(1.0f, -2.0f, 3.5f, -0.0f));
	bad += out[0] != 1.0f || out[1] != -2.0f || out[2] != 3.5f || fbits(out[3]) != 0x80000000u;
	vf4_storeu(out, vf4_set1(-7.25f));
	for (int i = 0; i < 4; i++)
		bad += out[i] != -7.25f;
	vf4_storeu(out, vf4_zero());
	for (int i = 0; i < 4; i++)
		bad += fbits(out[i]) != 0;
	vi4_storeu(iout, vi4_setr(5, -6, INT32_MAX, INT32_MIN));
	bad += iout[0] != 5 || iout[1] != -6 || iout[2] != INT32_MAX || iout[3] != INT32_MIN;
	vi4_storeu(iout, vi4_set1(-3));
	for (int i = 0; i < 4; i++)
		bad += iout[i] != -3;
	vi4_storeu(iout, vi4_zero());
	for (int i = 0; i < 4; i++)
		bad += iout[i] != 0;
	T_CHECK(bad == 0, "loads/stores (aligned, unaligned, u8), set1/setr/zero: %d wrong", bad);

	/* lanes and shuffles with constant indices */
	bad = 0;
	vf4 v = vf4_setr(10.0f, 11.0f, 12.0f, 13.0f);
	vi4 w = vi4_setr(20, 21, 22, 23);
	bad += vf4_get(v, 0) != 10.0f || vf4_get(v, 1) != 11.0f || vf4_get(v, 2) != 12.0f || vf4_get(v, 3) != 13.0f;
	bad += vi4_get(w, 0) != 20 || vi4_get(w, 1) != 21 || vi4_get(w, 2) != 22 || vi4_get(w, 3) != 23;
	bad += vf4_x(v) != 10.0f;
#define SHUF(i0, i1, i2, i3)                                                           \
	do {                                                                           \
		vf4_storeu(out, vf4_shuffle(v, i0, i1, i2, i3));                       \
		vi4_storeu(iout, vi4_shuffle(w, i0, i1, i2, i3));                      \
		int idx_[4] = { i0, i1, i2, i3 };                                      \
		for (int i = 0; i < 4; i++)                                            \
			bad += out[i] != 10.0f + idx_[i] || iout[i] != 20 + idx_[i];   \
	} while (0)
	SHUF(0, 1, 2, 3); SHUF(3, 2, 1, 0); SHUF(2, 3, 0, 1); SHUF(1, 0, 3, 2);
	SHUF(0, 0, 1, 1); SHUF(2, 2, 3, 3); SHUF(1, 2, 3, 0); SHUF(3, 0, 2, 1);
#undef SHUF
#define BC(i)                                                                          \
	do {                                                                           \
		vf4_storeu(out, vf4_bcast(v, i));                                      \
		vi4_storeu(iout, vi4_bcast(w, i));                                     \
		for (int k = 0; k < 4; k++)                                            \
			bad += out[k] != 10.0f + (i) || iout[k] != 20 + (i);           \
	} while (0)
	BC(0); BC(1); BC(2); BC(3);
#undef BC
	T_CHECK(bad == 0, "get/x/shuffle/bcast: %d wrong", bad);

	/* transpose */
	bad = 0;
	for (int it = 0; it < 100; it++) {
		float m[4][4], o[4][4];
		for (int i = 0; i < 4; i++)
			for (int j = 0; j < 4; j++)
				m[i][j] = gen_float();
		vf4 r0 = vf4_loadu(m[0]), r1 = vf4_loadu(m[1]), r2 = vf4_loadu(m[2]), r3 = vf4_loadu(m[3]);
		vf4_transpose(&r0, &r1, &r2, &r3);
		vf4_storeu(o[0], r0); vf4_storeu(o[1], r1); vf4_storeu(o[2], r2); vf4_storeu(o[3], r3);
		for (int i = 0; i < 4; i++)
			for (int j = 0; j < 4; j++)
				bad += fbits(o[i][j]) != fbits(m[j][i]);
	}
	T_CHECK(bad == 0, "vf4_transpose: %d entries wrong", bad);
}

/* --- horizontal ----------------------------------------------------------------- */

static float smin(float a, float b) { return F(a) < F(b) ? a : b; }
static float smax(float a, float b) { return F(a) > F(b) ? a : b; }

static void check_horizontal(void)
{
	int bad = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[4], r4[4];
		for (int i = 0; i < 4; i++)
			a[i] = gen_float();
		vf4 v = vf4_loadu(a);
		for (int op = 0; op < 2; op++) {
			float got = op ? vf4_hmax(v) : vf4_hmin(v);
			vf4_storeu(r4, op ? vf4_hmax4(v) : vf4_hmin4(v));
			float (*f)(float, float) = op ? smax : smin;
			ftz_mode = 0;
			float want = f(f(a[0], a[2]), f(a[1], a[3]));
			int ok = same_float(got, want);
			if (!ok && FTZ_ALLOWED) {
				ftz_mode = 1;
				ok = same_float(F(got), F(f(f(a[0], a[2]), f(a[1], a[3]))));
				ftz_mode = 0;
			}
			for (int i = 0; i < 4; i++)
				ok = ok && fbits(r4[i]) == fbits(got);
			if (!ok && bad++ < 3)
				printf("  h%s(%a %a %a %a) = %a want %a\n", op ? "max" : "min", a[0], a[1], a[2], a[3], got, want);
		}
	}
	T_CHECK(bad == 0, "vf4_hmin/hmax(4): %d wrong", bad);
}

/* --- approximations: bounded relative error ------------------------------------- */

static void check_fast(void)
{
	double worst_r = 0.0, worst_s = 0.0;
	for (int it = 0; it < N_ITER; it++) {
		float a[4], r[4], s[4];
		for (int i = 0; i < 4; i++) {
			/* normal, 2^-100 .. 2^100, both signs for rcp */
			float m = 1.0f + rndu();
			a[i] = ldexpf(m, (int)(rnd32() % 201) - 100);
			if (i == 3)
				a[i] = 1.0f + (float)it;   /* integers too */
		}
		vf4 v = vf4_loadu(a);
		vf4_storeu(s, vf4_rsqrt_fast(v));
		for (int i = 0; i < 4; i++)
			if (rnd32() & 1)
				a[i] = -a[i];
		vf4_storeu(r, vf4_rcp_fast(vf4_loadu(a)));
		for (int i = 0; i < 4; i++) {
			double er = fabs((double)r[i] * (double)a[i] - 1.0);
			double es = fabs((double)s[i] * sqrt(fabs((double)a[i])) - 1.0);
			if (!(er <= worst_r)) worst_r = er;
			if (!(es <= worst_s)) worst_s = es;
		}
	}
	T_CHECK(worst_r <= ldexp(1.0, -20), "vf4_rcp_fast relative error %.3g > 2^-20", worst_r);
	T_CHECK(worst_s <= ldexp(1.0, -20), "vf4_rsqrt_fast relative error %.3g > 2^-20", worst_s);
	printf("# %s: rcp_fast rel err %.3g, rsqrt_fast rel err %.3g\n", GLINT_SIMD_NAME, worst_r, worst_s);
}

/* --- 8 lanes: each vf8 op against its vf4 op on the two halves -------------- */

static int same_lanes(const float *got, const float *want, int n)
{
	int bad = 0;
	for (int i = 0; i < n; i++)
		bad += !same_float(got[i], want[i]);
	return bad;
}

static void check_wide8(void)
{
	int bad_f = 0, bad_c = 0, bad_m = 0, bad_i = 0, bad_x = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[8], b[8], r8[8], r4[8];
		int32_t ia[8], ib[8], i8[8], i4[8];
		for (int i = 0; i < 8; i++) {
			a[i] = gen_float();
			b[i] = (rnd32() & 3) == 0 ? a[i] : gen_float();
			ia[i] = ibits(rnd32() % 7 == 0 ? 0x7fffffffu : rnd32() % 9);
			ib[i] = ibits(rnd32() % 5 == 0 ? 0x80000000u : rnd32() % 9);
		}
		vf8 A = vf8_loadu(a), B = vf8_loadu(b);
		vf4 al = vf4_loadu(a), ah = vf4_loadu(a + 4), bl = vf4_loadu(b), bh = vf4_loadu(b + 4);
#define F8(op8, op4)                                                                        		vf8_storeu(r8, op8(A, B));                                                  		vf4_storeu(r4, op4(al, bl)); vf4_storeu(r4 + 4, op4(ah, bh));               		bad_f += same_lanes(r8, r4, 8);
		F8(vf8_add, vf4_add) F8(vf8_sub, vf4_sub) F8(vf8_mul, vf4_mul)
		F8(vf8_div, vf4_div) F8(vf8_min, vf4_min) F8(vf8_max, vf4_max)
#undef F8
		/* the fused ops, with a third operand (b reversed) */
		float c[8];
		for (int i = 0; i < 8; i++)
			c[i] = b[7 - i];
		vf8 C = vf8_loadu(c);
		vf4 cl = vf4_loadu(c), ch = vf4_loadu(c + 4);
		vf8_storeu(r8, vf8_fmadd_fast(A, B, C));
		vf4_storeu(r4, vf4_fmadd_fast(al, bl, cl)); vf4_storeu(r4 + 4, vf4_fmadd_fast(ah, bh, ch));
		bad_f += same_lanes(r8, r4, 8);
		vf8_storeu(r8, vf8_fmsub_fast(A, B, C));
		vf4_storeu(r4, vf4_fmsub_fast(al, bl, cl)); vf4_storeu(r4 + 4, vf4_fmsub_fast(ah, bh, ch));
		bad_f += same_lanes(r8, r4, 8);
#define C8(op8, op4) bad_c += vm8_movemask(op8(A, B)) != (vm4_movemask(op4(al, bl)) | vm4_movemask(op4(ah, bh)) << 4);
		C8(vf8_lt, vf4_lt) C8(vf8_le, vf4_le) C8(vf8_gt, vf4_gt)
		C8(vf8_ge, vf4_ge) C8(vf8_eq, vf4_eq) C8(vf8_ne, vf4_ne)
#undef C8
		int sign = 0;
		for (int i = 0; i < 8; i++)
			sign |= (int)(fbits(a[i]) >> 31) << i;
		bad_c += vm8_movemask(vf8_signmask(A)) != sign;
		/* select, mask algebra and the integer lanes on random masks */
		int x = (int)(rnd32() & 255), y = (int)(rnd32() & 255);
		vm8 mx = vm8_from_bits(x), my = vm8_from_bits(y);
		bad_m += vm8_movemask(mx) != x;
		bad_m += vm8_movemask(vm8_and(mx, my)) != (x & y);
		bad_m += vm8_movemask(vm8_or(mx, my)) != (x | y);
		bad_m += vm8_movemask(vm8_andnot(mx, my)) != (x & ~y & 255);
		vf8_storeu(r8, vf8_select(mx, A, B));
		for (int i = 0; i < 8; i++)
			r4[i] = (x >> i) & 1 ? a[i] : b[i];
		bad_m += same_lanes(r8, r4, 8);
		vi8 IA = vi8_loadu(ia), IB = vi8_loadu(ib);
		vi8_storeu(i8, IA);
		bad_i += memcmp(i8, ia, sizeof i8) != 0;
		vi8_storeu(i8, vi8_select(my, IA, IB));
		int lt = 0;
		for (int i = 0; i < 8; i++) {
			i4[i] = (y >> i) & 1 ? ia[i] : ib[i];
			lt |= (ia[i] < ib[i]) << i;
		}
		bad_i += memcmp(i8, i4, sizeof i8) != 0;
		bad_i += vm8_movemask(vi8_lt(IA, IB)) != lt;
		/* halves, splats, set1 */
		vf4_storeu(r8, vf8_lo(A)); vf4_storeu(r8 + 4, vf8_hi(A));
		bad_x += same_lanes(r8, a, 8);
		vf8_storeu(r8, vf8_from4(bl, bh));
		bad_x += same_lanes(r8, b, 8);
		/* every lane: AVX2 takes lane 0 by a broadcast, the others by a permute */
		vf8 s4[4] = { vf8_splat4(al, 0), vf8_splat4(al, 1), vf8_splat4(al, 2), vf8_splat4(al, 3) };
		for (int l = 0; l < 4; l++) {
			vf8_storeu(r8, s4[l]);
			for (int i = 0; i < 8; i++)
				r4[i] = a[l];
			bad_x += same_lanes(r8, r4, 8);
		}
		vf8_storeu(r8, vf8_set1(b[5]));
		for (int i = 0; i < 8; i++)
			r4[i] = b[5];
		bad_x += same_lanes(r8, r4, 8);
	}
	T_CHECK(bad_f == 0, "vf8 arithmetic: %d lanes differ from vf4 on the halves", bad_f);
	T_CHECK(bad_c == 0, "vf8 compares and signmask: %d masks differ", bad_c);
	T_CHECK(bad_m == 0, "vm8 masks and vf8_select: %d differ", bad_m);
	T_CHECK(bad_i == 0, "vi8 select and lt: %d differ", bad_i);
	T_CHECK(bad_x == 0, "vf8 halves, splat4, set1: %d lanes differ", bad_x);
	/* u16x8_compact: every mask against the plain loop */
	int bad_k = 0;
	for (int mask = 0; mask < 256; mask++) {
		uint16_t src[8], dst[8], want[8];
		int n = 0;
		for (int i = 0; i < 8; i++) {
			src[i] = (uint16_t)rnd32();
			if ((mask >> i) & 1)
				want[n++] = src[i];
		}
		int got = u16x8_compact(src, mask, dst);
		bad_k += got != n || memcmp(dst, want, (size_t)n * sizeof *dst) != 0;
	}
	T_CHECK(bad_k == 0, "u16x8_compact: %d of 256 masks wrong", bad_k);
}

/* --- 16 lanes: each vf16 op against its vf4 op on the four quarters -------- */

/* op4 on the quarters q of x and y into r */
#define QUARTERS(r, op4, x, y) \
	for (int q_ = 0; q_ < 4; q_++) \
		vf4_storeu((r) + 4 * q_, op4(vf4_loadu((x) + 4 * q_), vf4_loadu((y) + 4 * q_)))

static void check_wide16(void)
{
	int bad_f = 0, bad_c = 0, bad_m = 0, bad_x = 0;
	for (int it = 0; it < N_ITER; it++) {
		float a[16], b[16], c[16], r16[16], r4[16];
		for (int i = 0; i < 16; i++) {
			a[i] = gen_float();
			b[i] = (rnd32() & 3) == 0 ? a[i] : gen_float();
		}
		for (int i = 0; i < 16; i++)
			c[i] = b[15 - i];
		vf16 A = vf16_loadu(a), B = vf16_loadu(b), C = vf16_loadu(c);
#define F16(op16, op4) vf16_storeu(r16, op16(A, B)); QUARTERS(r4, op4, a, b); bad_f += same_lanes(r16, r4, 16);
		F16(vf16_add, vf4_add) F16(vf16_sub, vf4_sub) F16(vf16_mul, vf4_mul)
		F16(vf16_div, vf4_div) F16(vf16_min, vf4_min) F16(vf16_max, vf4_max)
#undef F16
		vf16_storeu(r16, vf16_fmadd_fast(A, B, C));
		for (int q = 0; q < 4; q++)
			vf4_storeu(r4 + 4 * q, vf4_fmadd_fast(vf4_loadu(a + 4 * q), vf4_loadu(b + 4 * q), vf4_loadu(c + 4 * q)));
		bad_f += same_lanes(r16, r4, 16);
		vf16_storeu(r16, vf16_fmsub_fast(A, B, C));
		for (int q = 0; q < 4; q++)
			vf4_storeu(r4 + 4 * q, vf4_fmsub_fast(vf4_loadu(a + 4 * q), vf4_loadu(b + 4 * q), vf4_loadu(c + 4 * q)));
		bad_f += same_lanes(r16, r4, 16);
#define C16(op16, op4) { int w_ = 0; for (int q = 0; q < 4; q++) \
			w_ |= vm4_movemask(op4(vf4_loadu(a + 4 * q), vf4_loadu(b + 4 * q))) << 4 * q; \
		bad_c += vm16_movemask(op16(A, B)) != w_; }
		C16(vf16_lt, vf4_lt) C16(vf16_le, vf4_le) C16(vf16_gt, vf4_gt)
		C16(vf16_ge, vf4_ge) C16(vf16_eq, vf4_eq) C16(vf16_ne, vf4_ne)
#undef C16
		int sign = 0;
		for (int i = 0; i < 16; i++)
			sign |= (int)(fbits(a[i]) >> 31) << i;
		bad_c += vm16_movemask(vf16_signmask(A)) != sign;
		int x = (int)(rnd32() & 0xffff), y = (int)(rnd32() & 0xffff);
		vm16 mx = vm16_from_bits(x), my = vm16_from_bits(y);
		bad_m += vm16_movemask(mx) != x;
		bad_m += vm16_movemask(vm16_and(mx, my)) != (x & y);
		bad_m += vm16_movemask(vm16_or(mx, my)) != (x | y);
		bad_m += vm16_movemask(vm16_andnot(mx, my)) != (x & ~y & 0xffff);
		vf16_storeu(r16, vf16_select(mx, A, B));
		for (int i = 0; i < 16; i++)
			r4[i] = (x >> i) & 1 ? a[i] : b[i];
		bad_m += same_lanes(r16, r4, 16);
		/* halves, splats, set1 */
		vf8_storeu(r16, vf16_lo(A)); vf8_storeu(r16 + 8, vf16_hi(A));
		bad_x += same_lanes(r16, a, 16);
		vf16_storeu(r16, vf16_from8(vf8_loadu(b), vf8_loadu(b + 8)));
		bad_x += same_lanes(r16, b, 16);
		vf4 al = vf4_loadu(a);
		vf16 s4[4] = { vf16_splat4(al, 0), vf16_splat4(al, 1), vf16_splat4(al, 2), vf16_splat4(al, 3) };
		for (int l = 0; l < 4; l++) {
			vf16_storeu(r16, s4[l]);
			for (int i = 0; i < 16; i++)
				r4[i] = a[l];
			bad_x += same_lanes(r16, r4, 16);
		}
		vf16_storeu(r16, vf16_set1(b[11]));
		for (int i = 0; i < 16; i++)
			r4[i] = b[11];
		bad_x += same_lanes(r16, r4, 16);
	}
	T_CHECK(bad_f == 0, "vf16 arithmetic: %d lanes differ from vf4 on the quarters", bad_f);
	T_CHECK(bad_c == 0, "vf16 compares and signmask: %d masks differ", bad_c);
	T_CHECK(bad_m == 0, "vm16 masks and vf16_select: %d differ", bad_m);
	T_CHECK(bad_x == 0, "vf16 halves, splat4, set1: %d lanes differ", bad_x);
}
#undef QUARTERS

int main(void)
{
	printf("# simd backend: %s\n", GLINT_SIMD_NAME);
	check_fop("add", v_add, s_add);
	check_fop("sub", v_sub, s_sub);
	check_fop("mul", v_mul, s_mul);
	check_fop("div", v_div, s_div);
	check_fop("min", v_min, s_min);
	check_fop("max", v_max, s_max);
	check_fop("madd", v_madd, s_madd);
	check_fop("msub", v_msub, s_msub);
	check_fop("nmadd", v_nmadd, s_nmadd);
	check_fop("fmadd_fast", v_fmadd_fast, s_fmadd_fast);
	check_fop("fmsub_fast", v_fmsub_fast, s_fmsub_fast);
	check_fop("sqrt", v_sqrt, s_sqrt);
	check_fop("rcp", v_rcp, s_rcp);
	check_fop("abs", v_abs, s_abs);
	check_fop("neg", v_neg, s_neg);
	check_fop("clamp", v_clamp, s_clamp);
	check_cmp("lt", v_lt, s_lt);
	check_cmp("le", v_le, s_le);
	check_cmp("gt", v_gt, s_gt);
	check_cmp("ge", v_ge, s_ge);
	check_cmp("eq", v_eq, s_eq);
	check_cmp("ne", v_ne, s_ne);
	check_masks();
	check_ints();
	check_convert();
	check_memory();
	check_horizontal();
	check_fast();
	check_wide8();
	check_wide16();

	/* madd is not fused: (1+2^-12)^2 - (1+2^-11) rounds the product first. */
	float x = 1.0f + ldexpf(1.0f, -12);
	float r = vf4_x(vf4_madd(vf4_set1(x), vf4_set1(x), vf4_set1(-(1.0f + ldexpf(1.0f, -11)))));
	T_CHECK(r == 0.0f, "vf4_madd must round the product (unfused): got %a, fused gives 2^-24", r);
	/* the same expression through the fused op: 2^-24 exactly where the build fuses */
	r = vf4_x(vf4_fmadd_fast(vf4_set1(x), vf4_set1(x), vf4_set1(-(1.0f + ldexpf(1.0f, -11)))));
	T_CHECK(r == (GLINT_SIMD_FUSED ? ldexpf(1.0f, -24) : 0.0f), "vf4_fmadd_fast: got %a, want %a (fused: %d)",
		r, GLINT_SIMD_FUSED ? ldexpf(1.0f, -24) : 0.0f, GLINT_SIMD_FUSED);
	printf("# %s: fused multiply-add %s\n", GLINT_SIMD_NAME, GLINT_SIMD_FUSED ? "yes" : "no");
	/* min/max pick b on NaN and on zeros of either sign (SSE order) */
	float nan = bitsf(0x7fc00000u);
	T_CHECK(vf4_x(vf4_min(vf4_set1(nan), vf4_set1(2.0f))) == 2.0f, "min(NaN, 2) = 2");
	T_CHECK(isnan(vf4_x(vf4_min(vf4_set1(2.0f), vf4_set1(nan)))), "min(2, NaN) = NaN");
	T_CHECK(fbits(vf4_x(vf4_min(vf4_set1(0.0f), vf4_set1(-0.0f)))) == 0x80000000u, "min(+0, -0) = -0");
	T_CHECK(fbits(vf4_x(vf4_max(vf4_set1(-0.0f), vf4_set1(0.0f)))) == 0u, "max(-0, +0) = +0");
	return t_done();
}
