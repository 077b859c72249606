/* smp.c - sampler kinds: regular, random, jittered, Halton, Sobol, blue noise.
 *
 * Every value is a pure function of (seed, pixel, index, dim): no tables are
 * filled at run time and nothing is shared between threads, so any schedule
 * gives the same image.
 *
 * regular  dims 0,1: the centres of an nx x ny grid (nx*ny = spp, as square as
 *          possible). Higher dims, in pairs (2g, 2g+1): the same grid's cell
 *          centres, with the cells shuffled per pixel and pair by a hashed
 *          permutation (otherwise every pair would repeat the pixel pattern).
 * jitter   the same strata with a uniform offset inside each cell: exactly one
 *          sample per stratum in every pair of dimensions (the 2D form of
 *          pbrt's stratified sampler, with Kensler's 2013 hashed permutation
 *          instead of a shuffled table).
 * random   a hash of (seed, pixel, index, dim).
 * halton   radical inverse in the dim-th prime base (Halton 1960), with Owen
 *          scrambling restricted to random affine digit permutations: the
 *          permutation of digit j is drawn from a hash of the seed, pixel,
 *          dimension and the j-1 digits above it (nested, as in Owen 1995),
 *          so every base-b elementary interval keeps its one point. Each
 *          pixel gets its own scramble. Dims beyond the prime table reuse the
 *          bases with independent scrambles (padding).
 * sobol    Owen-scrambled Sobol in 2D pairs (Burley 2020, "Practical
 *          Hash-based Owen Scrambling", JCGT 9(4)): dims (2g, 2g+1) are the
 *          first two Sobol dimensions (van der Corput and the Pascal matrix,
 *          a (0,2)-sequence), the sample index is shuffled by a nested
 *          uniform scramble seeded by (pixel, g) and each coordinate is
 *          Owen-scrambled with a seed of (pixel, dim). The first 2^k samples
 *          of a pixel form a (0,k,2)-net in every pair.
 * blue     the Sobol pairs with one scramble for the whole image, each pixel
 *          toroidally shifted (Cranley-Patterson rotation) by a per-dimension
 *          dither that is blue noise over the image: the R2 rank-1 lattice in
 *          pixel space (Roberts 2018, "The Unreasonable Effectiveness of
 *          Quasirandom Sequences"), shifted per dimension. Neighbouring pixels
 *          get anti-correlated sample sets, so the error is pushed to high
 *          frequencies (Georgiev & Fajardo 2016, "Blue-noise Dithered
 *          Sampling"). The dither needs the image width (smp_set_width);
 *          without it the pixel index runs along the golden-ratio R1 lattice. */
#include "smp.h"
#include "../simd/simd.h"
#include <math.h>
#include <string.h>

static const char *const names[SMP_COUNT] = { "regular", "random", "jitter", "halton", "sobol", "blue" };

void smp_init(struct smp *s, int kind, uint32_t seed, uint32_t spp)
{
	s->kind = kind;
	s->seed = seed;
	s->spp = spp ? spp : 1;
	s->width = 0;
}

void smp_set_width(struct smp *s, uint32_t width)
{
	s->width = width;
}

int smp_kind_from_name(const char *name)
{
	for (int k = 0; k < SMP_COUNT; k++)
		if (strcmp(name, names[k]) == 0)
			return k;
	return -1;
}

const char *smp_kind_name(int kind)
{
	return kind >= 0 && kind < SMP_COUNT ? names[kind] : "?";
}

/* mix3(a, b, c) = mix_tail(mix_head(a, b), c): callers that hash many c
 * for one (a, b) keep the head. */
static uint32_t mix_head(uint32_t a, uint32_t b) { return smp_hash(a ^ (b * 0x9e3779b9U)); }
static uint32_t mix_tail(uint32_t h, uint32_t c) { return smp_hash(h ^ (c * 0x85ebca6bU + 0x68e31da4U)); }
static uint32_t mix3(uint32_t a, uint32_t b, uint32_t c) { return mix_tail(mix_head(a, b), c); }

static uint32_t rnd(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	return smp_hash(mix3(s->seed, pixel, index) ^ smp_hash(dim + 0x68e31da4U));
}

/* The largest float below 1, where rounding would otherwise give 1. */
static float below_one(float u)
{
	return u < 1.0f ? u : 0x1.fffffep-1f;
}

/* ---- grids ---- */

/* An nx x ny grid with nx*ny = spp, as square as possible. */
static void grid_dims(uint32_t spp, uint32_t *nx, uint32_t *ny)
{
	uint32_t n = (uint32_t)sqrtf((float)spp);
	while (n > 1 && spp % n)
		n--;
	*ny = n;
	*nx = spp / n;
}

/* A bijection of [0, mask] (mask = 2^k - 1): multiplications by odd numbers,
 * additions and xor-shifts to the right are each invertible modulo 2^k. */
static uint32_t perm_round(uint32_t i, uint32_t mask, uint32_t seed)
{
	i ^= seed;
	i *= 0xe170893dU;
	i ^= seed >> 16;
	i ^= (i & mask) >> 4;
	i ^= seed >> 8;
	i *= 0x0929eb3fU;
	i ^= seed >> 23;
	i ^= (i & mask) >> 1;
	i *= 1U | seed >> 27;
	i *= 0x6935fa69U;
	i ^= (i & mask) >> 11;
	i *= 0x74dcb303U;
	i ^= (i & mask) >> 2;
	i *= 0x9e501cc3U;
	i ^= (i & mask) >> 2;
	i *= 0xc860a3dfU;
	i &= mask;
	i ^= i >> 5;
	return i & mask;
}

/* Hashed permutation of [0, n): cycle-walking over the next power of two
 * (Kensler 2013, "Correlated Multi-Jittered Sampling"). */
static uint32_t permute(uint32_t i, uint32_t n, uint32_t seed)
{
	if (n <= 1)
		return 0;
	uint32_t mask = n - 1;
	mask |= mask >> 1; mask |= mask >> 2; mask |= mask >> 4; mask |= mask >> 8; mask |= mask >> 16;
	do
		i = perm_round(i, mask, seed);
	while (i >= n);
	return i;
}

static float grid_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	uint32_t nx, ny;
	grid_dims(s->spp, &nx, &ny);
	uint32_t round = index / s->spp, i = index % s->spp;
	uint32_t pair = dim >> 1;
	uint32_t cell = i;
	if (pair > 0 || round > 0)
		cell = permute(i, s->spp, mix3(s->seed + pair, pixel, round));
	uint32_t c = (dim & 1) == 0 ? cell % nx : cell / nx;
	uint32_t n = (dim & 1) == 0 ? nx : ny;
	float off = s->kind == SMP_REGULAR ? 0.5f : smp_to_float(rnd(s, pixel, index, dim));
	return below_one(((float)c + off) / (float)n);
}

/* ---- Halton ---- */

static const uint16_t primes[64] = {
	2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53,
	59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127, 131,
	137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193, 197, 199, 211, 223,
	227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307, 311
};

/* Owen-scrambled radical inverse of i in base b. Digit j of the result is
 * (a_j * d_j + c_j) mod b with a_j != 0, which is a permutation of the digits
 * since b is prime; a_j and c_j hash the seed and the digits d_1..d_{j-1}
 * (the prefix), so each subinterval is permuted independently. Digits go on
 * past the last non-zero digit of i (those zeros are scrambled too) until
 * b^-j is below float resolution. */
static float halton_owen(uint32_t i, uint32_t b, uint32_t seed)
{
	double inv = 1.0 / (double)b, scale = inv, x = 0.0;
	uint32_t h = smp_hash(seed);
	/* digits until b^-j is below float resolution (2^-25) */
	while (scale > 3e-8) {
		uint32_t d = i % b;
		i /= b;
		/* one hash per digit: it draws this digit's permutation, and the
		 * next digit's hash mixes it with this digit (the prefix chain) */
		uint32_t hh = smp_hash(h);
		uint32_t a = 1 + (hh >> 16) % (b - 1);
		uint32_t c = (hh & 0xffffU) % b;
		uint32_t dd = (a * d + c) % b;
		x += (double)dd * scale;
		scale *= inv;
		h = hh ^ ((d + 1) * 0x27d4eb2dU);
	}
	float u = (float)x;
	return below_one(u);
}

static float halton_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	uint32_t b = primes[dim % 64];
	return halton_owen(index, b, mix3(s->seed, pixel, dim));
}

/* ---- Sobol ---- */

static inline uint32_t rev32(uint32_t x)
{
	x = (x << 24) | ((x & 0xff00U) << 8) | ((x >> 8) & 0xff00U) | (x >> 24);   /* a byte swap, one instruction where there is one */
	x = ((x & 0x0f0f0f0fU) << 4) | ((x & 0xf0f0f0f0U) >> 4);
	x = ((x & 0x33333333U) << 2) | ((x & 0xccccccccU) >> 2);
	x = ((x & 0x55555555U) << 1) | ((x & 0xaaaaaaaaU) >> 1);
	return x;
}

/* Nested uniform (Owen) scramble of the bits of a fraction, most
 * significant first, done on its bit reversal r: a hash whose every output
 * bit depends only on the input bits below it (additions and
 * multiplications carry upwards only) flips bit j by a function of the bits
 * above j in the fraction (Laine & Karras 2011; the constants of Burley
 * 2020). Takes and returns bit-reversed fractions, which is the order the
 * Sobol dimensions come in (sobol2_rev): a sample reverses its bits three
 * times, not four. */
static uint32_t owen_rev(uint32_t r, uint32_t seed)
{
	r ^= r * 0x3d20adeaU;
	r += seed;
	r *= (seed >> 16) | 1U;
	r ^= r * 0x05526c56U;
	r ^= r * 0x53a22864U;
	return r;
}

/* The first two Sobol dimensions of index i, bit-reversed (bit j = the
 * fraction's bit 2^-(j+1)). Dimension 0 is the van der Corput sequence: i
 * itself. Dimension 1 multiplies by the Pascal matrix mod 2, whose column k
 * has bit j set when j is a submask of k (Lucas' theorem): bit j of the
 * result is the XOR of the bits k of i that are supermasks of j, which five
 * shift-and-XOR steps give (one per bit of j), where the textbook loop over
 * generator columns takes one unpredictable branch per bit of i. The two
 * gave the same values for 5e7 random indices when this replaced the loop;
 * test_smp checks the (0,2)-sequence property up to 4096 samples. */
static uint32_t sobol2_rev(uint32_t i, int d)
{
	if (d == 0)
		return i;
	i ^= (i >> 1) & 0x55555555U;
	i ^= (i >> 2) & 0x33333333U;
	i ^= (i >> 4) & 0x0f0f0f0fU;
	i ^= (i >> 8) & 0x00ff00ffU;
	i ^= (i >> 16) & 0x0000ffffU;
	return i;
}

/* The Owen-scrambled index that the two dimensions of a pair share. */
static uint32_t sobol_index(uint32_t index, uint32_t index_seed)
{
	return rev32(owen_rev(rev32(index), index_seed));
}

/* Dimension dim (its pair's scrambled index si) as a scrambled 32-bit fraction. */
static uint32_t sobol_dim(uint32_t si, uint32_t dim, uint32_t seed)
{
	return rev32(owen_rev(sobol2_rev(si, (int)(dim & 1)), seed));
}

/* The scramble seeds of a pair's index and of a dimension, from the heads
 * pair_head / dim_head of (seed, pixel). */
static uint32_t pair_head(uint32_t seed, uint32_t pixel) { return mix_head(seed, pixel); }
static uint32_t dim_head(uint32_t seed, uint32_t pixel) { return mix_head(seed ^ 0xa511e9b3U, pixel); }
static uint32_t pair_seed(uint32_t head, uint32_t dim) { return mix_tail(head, (dim >> 1) * 2 + 0x1000U); }
static uint32_t dim_seed(uint32_t head, uint32_t dim) { return mix_tail(head, dim); }

/* ---- blue noise ---- */

/* R2 dither of pixel (x, y), shifted per dimension: 32-bit fixed point of
 * frac(x/g + y/g^2), g the plastic number 1.3247... (wraps exactly). */
static uint32_t blue_dither(const struct smp *s, uint32_t pixel, uint32_t dim)
{
	uint32_t sh = mix3(s->seed ^ 0x3c6ef372U, dim, 0x51edU);
	if (s->width == 0)
		return (pixel + (sh & 0xffffU)) * 0x9e3779b9U + sh;   /* R1: frac(i/phi) */
	uint32_t x = pixel % s->width + (sh & 0xffU), y = pixel / s->width + ((sh >> 8) & 0xffU);
	/* the two dims of a pair swap the lattice's generators, so that the
	 * shift vector, not only each coordinate, is spread over the torus */
	if (dim & 1)
		return x * 0x91e10da6U + y * 0xc13fa9a9U + (sh & 0xffff0000U);
	return x * 0xc13fa9a9U + y * 0x91e10da6U + (sh & 0xffff0000U);
}

/* Blue noise: one Sobol sequence for all pixels, shifted per pixel. */
#define BLUE_PIXEL 0x7fffffffU

/* Dimensions dim .. dim + n - 1 of Sobol or blue noise one at a time, each
 * pair's scrambled index once for its two dimensions: the form for builds
 * whose vi4 is not a vector unit (SIMD=scalar), where the lanes of
 * sobol_fill cost 1.35x these instructions (callgrind on a 64x64 16 spp
 * cornell path render: 195M instead of 145M; with SSE/AVX2 lanes, 90M). */
static void sobol_fill_pairs(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim, uint32_t n, float *out)
{
	uint32_t spix = s->kind == SMP_SOBOL ? pixel : BLUE_PIXEL, si = 0, pair = UINT32_MAX;
	uint32_t ph = pair_head(s->seed, spix), dh = dim_head(s->seed, spix);
	for (uint32_t k = 0; k < n; k++) {
		uint32_t d = dim + k;
		if (d >> 1 != pair) {
			pair = d >> 1;
			si = sobol_index(index, pair_seed(ph, d));
		}
		uint32_t x = sobol_dim(si, d, dim_seed(dh, d));
		out[k] = smp_to_float(s->kind == SMP_SOBOL ? x : x + blue_dither(s, pixel, d));
	}
}

#ifdef GLINT_SIMD_SCALAR
#define SOBOL_LANES 0   /* vi4 is four scalars: sobol_fill_pairs */
#else
#define SOBOL_LANES 1
#endif

/* One dimension of Sobol or blue noise: the scalar form of sobol_fill. */
static float sobol_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	uint32_t spix = s->kind == SMP_SOBOL ? pixel : BLUE_PIXEL;
	uint32_t si = sobol_index(index, pair_seed(pair_head(s->seed, spix), dim));
	uint32_t x = sobol_dim(si, dim, dim_seed(dim_head(s->seed, spix), dim));
	return smp_to_float(s->kind == SMP_SOBOL ? x : x + blue_dither(s, pixel, dim));
}

/* ---- Sobol and blue noise, in vectors ----
 *
 * The same integer steps as sobol_index and sobol_dim, in the lanes of a
 * vi4 (simd.h). Integer additions, multiplications (low 32 bits), shifts
 * and logic are exact on every ISA, so the values are smp_get's, bit for
 * bit (test_smp checks it). The index's first bit reversal is done once per
 * call, not once per pair, and there is no branch per dimension: 90M
 * instead of 145M sampler instructions on a 64x64 16 spp cornell path
 * render (callgrind, SIMD=avx2), about 2% less CPU time (the lanes'
 * multiplications have a long latency). */

/* A u32 constant in every lane. */
static inline vi4 vu(uint32_t x)
{
	int32_t i;
	memcpy(&i, &x, sizeof i);
	return vi4_set1(i);
}

static inline vi4 hash4(vi4 x)   /* smp_hash per lane */
{
	x = vi4_xor(x, vi4_srl(x, 16));
	x = vi4_mul(x, vu(0x7feb352dU));
	x = vi4_xor(x, vi4_srl(x, 15));
	x = vi4_mul(x, vu(0x846ca68bU));
	return vi4_xor(x, vi4_srl(x, 16));
}

static inline vi4 mix_tail4(uint32_t h, vi4 c)
{
	return hash4(vi4_xor(vu(h), vi4_add(vi4_mul(c, vu(0x85ebca6bU)), vu(0x68e31da4U))));
}

static inline vi4 owen_rev4(vi4 r, vi4 seed)
{
	r = vi4_xor(r, vi4_mul(r, vu(0x3d20adeaU)));
	r = vi4_add(r, seed);
	r = vi4_mul(r, vi4_or(vi4_srl(seed, 16), vu(1)));
	r = vi4_xor(r, vi4_mul(r, vu(0x05526c56U)));
	return vi4_xor(r, vi4_mul(r, vu(0x53a22864U)));
}

/* Swap the bit groups of width w selected by mask m and ~m. */
static inline vi4 swap4(vi4 x, uint32_t m, int w)
{
	return vi4_or(vi4_sll(vi4_and(x, vu(m)), w), vi4_and(vi4_srl(x, w), vu(m)));
}

static inline vi4 rev4(vi4 x)    /* rev32 per lane */
{
	x = vi4_or(vi4_sll(x, 16), vi4_srl(x, 16));
	x = swap4(x, 0x00ff00ffU, 8);
	x = swap4(x, 0x0f0f0f0fU, 4);
	x = swap4(x, 0x33333333U, 2);
	return swap4(x, 0x55555555U, 1);
}

static inline vi4 pascal4(vi4 i)  /* sobol2_rev(i, 1) per lane */
{
	i = vi4_xor(i, vi4_and(vi4_srl(i, 1), vu(0x55555555U)));
	i = vi4_xor(i, vi4_and(vi4_srl(i, 2), vu(0x33333333U)));
	i = vi4_xor(i, vi4_and(vi4_srl(i, 4), vu(0x0f0f0f0fU)));
	i = vi4_xor(i, vi4_and(vi4_srl(i, 8), vu(0x00ff00ffU)));
	return vi4_xor(i, vi4_and(vi4_srl(i, 16), vu(0x0000ffffU)));
}

/* Dimensions d .. d+3 as scrambled 32-bit fractions: rindex is
 * rev32(index), ph and dh the pair and dimension heads. Lanes of one pair
 * both scramble its index (the same value twice): cheaper, counted, than
 * scrambling four pairs in one vector and interleaving them through memory. */
static inline vi4 sobol4(uint32_t rindex, uint32_t ph, uint32_t dh, uint32_t d)
{
	vi4 dims = vi4_add(vu(d), vi4_setr(0, 1, 2, 3));
	vi4 one = vu(1);
	/* pair_seed and sobol_index of each lane's pair */
	vi4 si = rev4(owen_rev4(vu(rindex), mix_tail4(ph, vi4_add(vi4_andnot(dims, one), vu(0x1000U)))));
	/* odd lanes take the Pascal matrix's dimension: a mask of all ones there */
	vi4 odd = vi4_sub(vi4_zero(), vi4_and(dims, one));
	vi4 x = vi4_xor(si, vi4_and(vi4_xor(pascal4(si), si), odd));
	return rev4(owen_rev4(x, mix_tail4(dh, dims)));
}

/* Dimensions dim .. dim + n - 1 of Sobol or blue noise, four at a time. */
static void sobol_fill(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim, uint32_t n, float *out)
{
	int blue = s->kind != SMP_SOBOL;
	uint32_t spix = blue ? BLUE_PIXEL : pixel;
	uint32_t ph = pair_head(s->seed, spix), dh = dim_head(s->seed, spix), ri = rev32(index);
	const vf4 scale = vf4_set1(1.0f / 16777216.0f);   /* smp_to_float's */
	for (uint32_t k = 0; k < n; k += 4) {
		vi4 x = sobol4(ri, ph, dh, dim + k);
		if (blue) {
			int32_t xs[4];
			vi4_storeu(xs, x);
			for (uint32_t j = 0; j < 4; j++)
				xs[j] = (int32_t)((uint32_t)xs[j] + blue_dither(s, pixel, dim + k + j));
			x = vi4_loadu(xs);
		}
		vf4 f = vf4_mul(vf4_from_vi4(vi4_srl(x, 8)), scale);
		if (n - k >= 4) {
			vf4_storeu(out + k, f);
		} else {
			float t[4];
			vf4_storeu(t, f);
			for (uint32_t j = 0; k + j < n; j++)
				out[k + j] = t[j];
		}
	}
}

float smp_get(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim)
{
	switch (s->kind) {
	case SMP_REGULAR:
	case SMP_JITTER:
		return grid_get(s, pixel, index, dim);
	case SMP_HALTON:
		return halton_get(s, pixel, index, dim);
	case SMP_SOBOL:
	case SMP_BLUE:
		return sobol_get(s, pixel, index, dim);
	default:
		return smp_to_float(rnd(s, pixel, index, dim));
	}
}

void smp_fill(const struct smp *s, uint32_t pixel, uint32_t index, uint32_t dim, uint32_t n, float *out)
{
	if (s->kind == SMP_SOBOL || s->kind == SMP_BLUE) {
		if (SOBOL_LANES)
			sobol_fill(s, pixel, index, dim, n, out);
		else
			sobol_fill_pairs(s, pixel, index, dim, n, out);
		return;
	}
	for (uint32_t k = 0; k < n; k++)
		out[k] = smp_get(s, pixel, index, dim + k);
}
