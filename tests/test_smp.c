/* test_smp.c - samplers: range, determinism, stratification, convergence. */
#include "t.h"
#include "../src/smp.h"
#include <math.h>

static void range_and_determinism(int kind)
{
	struct smp s, s2;
	smp_init(&s, kind, 7, 16);
	smp_set_width(&s, 37);
	smp_init(&s2, kind, 7, 16);
	smp_set_width(&s2, 37);
	int bad = 0, diff = 0;
	for (uint32_t p = 0; p < 50; p++)
		for (uint32_t i = 0; i < 40; i++)
			for (uint32_t d = 0; d < 70; d++) {
				float u = smp_get(&s, p * 7919u, i, d);
				if (!(u >= 0.0f && u < 1.0f))
					bad++;
				if (u != smp_get(&s2, p * 7919u, i, d))
					diff++;
			}
	T_CHECK(bad == 0, "%s: %d values outside [0,1)", smp_kind_name(kind), bad);
	T_CHECK(diff == 0, "%s: %d values differ between two identical samplers", smp_kind_name(kind), diff);
	/* smp_fill: the values of smp_get, bit for bit, from odd and even first dimensions */
	int fill_diff = 0;
	for (uint32_t p = 0; p < 20; p++)
		for (uint32_t i = 0; i < 20; i++)
			for (uint32_t d0 = 0; d0 < 9; d0++)
				for (uint32_t n = 0; n <= 7; n++) {
					float u[7];
					smp_fill(&s, p * 7919u, i, d0, n, u);
					for (uint32_t k = 0; k < n; k++)
						fill_diff += u[k] != smp_get(&s, p * 7919u, i, d0 + k);
				}
	T_CHECK(fill_diff == 0, "%s: %d smp_fill values differ from smp_get", smp_kind_name(kind), fill_diff);
	/* a different seed changes the values (regular grids excepted: dims 0,1 are fixed) */
	struct smp s3;
	smp_init(&s3, kind, 8, 16);
	int same = 0;
	for (uint32_t i = 0; i < 16; i++)
		same += smp_get(&s, 3, i, 5) == smp_get(&s3, 3, i, 5);
	T_CHECK(kind == SMP_REGULAR || same < 4, "%s: seed changes nothing (%d/16 equal)", smp_kind_name(kind), same);
}

/* Exactly one sample per cell of the nx x ny grid in dims (d, d+1). */
static void grid_strata(int kind, uint32_t spp, uint32_t nx, uint32_t ny)
{
	struct smp s;
	smp_init(&s, kind, 3, spp);
	int bad = 0;
	for (uint32_t p = 0; p < 20; p++)
		for (uint32_t d = 0; d < 10; d += 2)
			for (uint32_t round = 0; round < 2; round++) {
				int cnt[64] = { 0 };
				for (uint32_t i = 0; i < spp; i++) {
					float u = smp_get(&s, p, round * spp + i, d), v = smp_get(&s, p, round * spp + i, d + 1);
					cnt[(int)(v * (float)ny) * (int)nx + (int)(u * (float)nx)]++;
				}
				for (uint32_t c = 0; c < spp; c++)
					bad += cnt[c] != 1;
			}
	T_CHECK(bad == 0, "%s spp=%u: %d strata without exactly one sample", smp_kind_name(kind), spp, bad);
}

/* The first 2^k samples of a pixel: one in every base-2 elementary interval
 * of volume 2^-k (2^a x 2^(k-a) boxes), in dims (d, d+1). */
static void sobol_nets(int kind)
{
	struct smp s;
	smp_init(&s, kind, 11, 1);
	smp_set_width(&s, 17);
	int bad = 0;
	for (uint32_t p = 0; p < 8; p++)
		for (uint32_t d = 0; d < 8; d += 2)
			for (int k = 0; k <= 8; k++) {
				uint32_t n = 1u << k;
				for (int a = 0; a <= k; a++) {
					static int cnt[256];
					memset(cnt, 0, sizeof cnt);
					for (uint32_t i = 0; i < n; i++) {
						uint32_t x = (uint32_t)(smp_get(&s, p, i, d) * (float)(1u << a));
						uint32_t y = (uint32_t)(smp_get(&s, p, i, d + 1) * (float)(1u << (k - a)));
						cnt[y * (1u << a) + x]++;
					}
					for (uint32_t c = 0; c < n; c++)
						bad += cnt[c] != 1;
				}
			}
	/* one pixel's first pair up to 4096 samples: the Sobol dimension's high
	 * index bits (smp.c computes it by a transform, not the column loop) */
	static int cnt[4096];
	for (int k = 9; k <= 12; k++) {
		uint32_t n = 1u << k;
		for (int a = 0; a <= k; a++) {
			memset(cnt, 0, sizeof cnt);
			for (uint32_t i = 0; i < n; i++) {
				uint32_t x = (uint32_t)(smp_get(&s, 5, i, 0) * (float)(1u << a));
				uint32_t y = (uint32_t)(smp_get(&s, 5, i, 1) * (float)(1u << (k - a)));
				cnt[y * (1u << a) + x]++;
			}
			for (uint32_t c = 0; c < n; c++)
				bad += cnt[c] != 1;
		}
	}
	T_CHECK(bad == 0, "%s: %d empty or doubled elementary intervals in the first 2^k samples",
		smp_kind_name(kind), bad);
}

/* smp_fill computes Sobol and blue noise four dimensions at a time in
 * vectors (simd.h), smp_get one at a time in scalar code: the same values
 * to the bit for long runs, far dimensions, large indices and every start
 * and tail of a vector. */
static void fill_wide(int kind)
{
	struct smp s;
	smp_init(&s, kind, 0x9e3779b9u, 64);
	smp_set_width(&s, 640);
	int diff = 0, runs = 0;
	const uint32_t index[] = { 0, 1, 63, 64, 1000, 65535, 1u << 20, 0x7fffffffu, 0xfffffffeu, 0xffffffffu };
	const uint32_t dim0[] = { 0, 1, 2, 3, 5, 6, 7, 998, 999, 4093, 65535, 0xfffffff0u };
	for (uint32_t p = 0; p < 6; p++)
		for (size_t i = 0; i < sizeof index / sizeof *index; i++)
			for (size_t d = 0; d < sizeof dim0 / sizeof *dim0; d++)
				for (uint32_t n = 1; n <= 15; n++) {
					float u[15];
					uint32_t pixel = p * 104729u + 17u;
					smp_fill(&s, pixel, index[i], dim0[d], n, u);
					for (uint32_t k = 0; k < n; k++)
						diff += u[k] != smp_get(&s, pixel, index[i], dim0[d] + k);
					runs++;
				}
	T_CHECK(diff == 0, "%s: %d of the values of %d smp_fill runs differ from smp_get", smp_kind_name(kind), diff, runs);
}

/* A pixel's samples in aligned blocks of 2^k (j 2^k .. (j+1) 2^k - 1, what
 * one pass of a progressive or time-budgeted render adds) are each a
 * (0,k,2)-net in every pair, far pairs too: the index scramble maps aligned
 * blocks onto aligned blocks (it flips an index bit by the bits above it),
 * and the Sobol pair is a (0,2)-sequence. */
static void sobol_blocks(void)
{
	struct smp s;
	smp_init(&s, SMP_SOBOL, 21, 1);
	int bad = 0;
	const uint32_t dims[] = { 0, 2, 6, 40, 1000 };
	for (uint32_t p = 0; p < 4; p++)
		for (size_t q = 0; q < sizeof dims / sizeof *dims; q++)
			for (int k = 1; k <= 6; k++)
				for (uint32_t j = 1; j < 4; j++) {
					uint32_t n = 1u << k;
					for (int a = 0; a <= k; a++) {
						int cnt[64] = { 0 };
						for (uint32_t i = 0; i < n; i++) {
							float u[2];
							smp_fill(&s, p, j * n + i, dims[q], 2, u);
							uint32_t x = (uint32_t)(u[0] * (float)(1u << a));
							uint32_t y = (uint32_t)(u[1] * (float)(1u << (k - a)));
							cnt[y * (1u << a) + x]++;
						}
						for (uint32_t c = 0; c < n; c++)
							bad += cnt[c] != 1;
					}
				}
	T_CHECK(bad == 0, "sobol: %d empty or doubled elementary intervals in later aligned blocks", bad);
}

/* Halton dims 0,1 are bases 2 and 3: the first 2^a 3^b samples put one point
 * in each 2^-a x 3^-b box (scrambling permutes digits, keeping this). */
static void halton_strata(void)
{
	struct smp s;
	smp_init(&s, SMP_HALTON, 5, 1);
	int bad = 0;
	const uint32_t ab[][2] = { { 2, 2 }, { 3, 1 }, { 1, 3 }, { 4, 2 } };
	for (uint32_t p = 0; p < 10; p++)
		for (int q = 0; q < 4; q++) {
			uint32_t nx = 1u << ab[q][0], ny = 1;
			for (uint32_t j = 0; j < ab[q][1]; j++)
				ny *= 3;
			static int cnt[1024];
			memset(cnt, 0, sizeof cnt);
			for (uint32_t i = 0; i < nx * ny; i++) {
				uint32_t x = (uint32_t)(smp_get(&s, p, i, 0) * (float)nx);
				uint32_t y = (uint32_t)(smp_get(&s, p, i, 1) * (float)ny);
				cnt[y * nx + x]++;
			}
			for (uint32_t c = 0; c < nx * ny; c++)
				bad += cnt[c] != 1;
		}
	T_CHECK(bad == 0, "halton: %d boxes without exactly one sample", bad);
	/* the third dimension is base 5: the first 25 samples fill the 25 fifths-of-fifths in (dim2) */
	int bad5 = 0;
	for (uint32_t p = 0; p < 10; p++) {
		int cnt[25] = { 0 };
		for (uint32_t i = 0; i < 25; i++)
			cnt[(int)(smp_get(&s, p, i, 2) * 25.0f)]++;
		for (int c = 0; c < 25; c++)
			bad5 += cnt[c] != 1;
	}
	T_CHECK(bad5 == 0, "halton base 5: %d of 25 intervals without exactly one sample", bad5);
}

/* RMS error over P pixels (independent scrambles) of the N-sample estimate of
 * the integral of exp(x + y) over the unit square, (e-1)^2; the slope of
 * log RMSE against log N, by least squares over N = 16..1024. */
static double slope(int kind, int P)
{
	const double want = (exp(1.0) - 1.0) * (exp(1.0) - 1.0);
	double lx[4], ly[4];
	for (int q = 0; q < 4; q++) {
		uint32_t n = 16u << (2 * q);
		struct smp s;
		smp_init(&s, kind, 1234, n);
		smp_set_width(&s, 8);
		double se = 0.0;
		for (int p = 0; p < P; p++) {
			double sum = 0.0;
			for (uint32_t i = 0; i < n; i++) {
				/* dims 2,3: the integrator's dimensions, not the pixel's */
				double x = smp_get(&s, (uint32_t)p, i, 2), y = smp_get(&s, (uint32_t)p, i, 3);
				sum += exp(x + y);
			}
			double e = sum / n - want;
			se += e * e;
		}
		lx[q] = log((double)n);
		ly[q] = 0.5 * log(se / P);
	}
	return t_slope(lx, ly, 4);
}

/* Blue noise: the per-pixel errors of neighbouring pixels cancel, so the
 * error averaged over 4x4 pixel blocks is much smaller than for independent
 * pixels, where it would shrink by 1/4 in RMS. */
static double block_ratio1(int kind, uint32_t seed)
{
	const double want = (exp(1.0) - 1.0) * (exp(1.0) - 1.0);
	enum { W = 32, N = 4 };
	struct smp s;
	smp_init(&s, kind, seed, N);
	smp_set_width(&s, W);
	double err[W * W], pix = 0.0, blk = 0.0;
	for (uint32_t p = 0; p < W * W; p++) {
		double sum = 0.0;
		for (uint32_t i = 0; i < N; i++)
			sum += exp((double)smp_get(&s, p, i, 2) + smp_get(&s, p, i, 3));
		err[p] = sum / N - want;
		pix += err[p] * err[p];
	}
	for (int by = 0; by < W; by += 4)
		for (int bx = 0; bx < W; bx += 4) {
			double m = 0.0;
			for (int y = 0; y < 4; y++)
				for (int x = 0; x < 4; x++)
					m += err[(by + y) * W + bx + x] / 16.0;
			blk += m * m;
		}
	return sqrt(blk / (W * W / 16)) / sqrt(pix / (W * W));
}

/* Averaged over 8 seeds: one image's ratio varies by ~20%. */
static double block_ratio(int kind)
{
	double r = 0.0;
	for (uint32_t k = 0; k < 8; k++)
		r += block_ratio1(kind, 99 + 1000 * k) / 8.0;
	return r;
}

int main(void)
{
	for (int k = 0; k < SMP_COUNT; k++)
		range_and_determinism(k);
	T_CHECK(smp_kind_from_name("sobol") == SMP_SOBOL && smp_kind_from_name("nope") == -1, "names");

	grid_strata(SMP_JITTER, 16, 4, 4);
	grid_strata(SMP_JITTER, 12, 4, 3);
	grid_strata(SMP_REGULAR, 16, 4, 4);
	grid_strata(SMP_JITTER, 7, 7, 1);
	sobol_nets(SMP_SOBOL);
	fill_wide(SMP_SOBOL);
	fill_wide(SMP_BLUE);
	sobol_blocks();
	halton_strata();

	/* Slopes: with P pixels the RMSE at each N has a relative spread of about
	 * 1/sqrt(2P) (9% for P = 64), i.e. +-0.09 in log, and the fit runs over
	 * ln(64) = 4.2, so the slope is good to about +-0.05; the bounds below
	 * leave 3x that. Random must be -1/2; Owen-scrambled nets on a smooth
	 * integrand reach -3/2 (Owen 1997), jittered 2D grids -1. */
	int P = t_emulated() ? 24 : 64;
	double sr = slope(SMP_RANDOM, P);
	T_NEAR(sr, -0.5, t_emulated() ? 0.25 : 0.15, "random: error must fall as N^-1/2");
	double sj = slope(SMP_JITTER, P), ss = slope(SMP_SOBOL, P), sh = slope(SMP_HALTON, P), sb = slope(SMP_BLUE, P);
	printf("slopes: random %.3f jitter %.3f sobol %.3f halton %.3f blue %.3f\n", sr, sj, ss, sh, sb);
	T_CHECK(sj < -0.85, "jitter slope %.3f, want <= -1 (stratified 2D)", sj);
	T_CHECK(ss < -1.1, "sobol slope %.3f, want about -1.5", ss);
	T_CHECK(sh < -0.9, "halton slope %.3f, want faster than random", sh);
	T_CHECK(sb < -0.85, "blue slope %.3f, want faster than random", sb);

	double rb = block_ratio(SMP_BLUE), rs = block_ratio(SMP_SOBOL), rr = block_ratio(SMP_RANDOM);
	printf("4x4 block error / pixel error: blue %.3f sobol %.3f random %.3f (white noise: 0.25)\n", rb, rs, rr);
	T_CHECK(rb < 0.7 * rs && rb < 0.7 * rr, "blue noise: block error %.3f not below white (%.3f, %.3f)", rb, rs, rr);
	return t_done();
}
