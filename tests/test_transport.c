/* test_transport.c - the integrators against the closed forms of
 * ../shared/ACCURACY.md, evaluated by calling them directly on a fixed ray
 * (no render loop), plus agreement and reproducibility checks.
 *
 * Tolerances: ACCURACY.md's rule is +-0.5% at 3 sigma, i.e. a relative
 * standard error <= 0.17%, N >= (s/0.0017)^2 for a per-sample relative std s.
 * Each case states s (measured once, max over the methods it runs; the
 * comments give the measurements) and a relative tolerance tol (0.5%, or 1%
 * where s > 0.5, to keep the test fast: the BSDF-only reference, off-axis
 * points, rho = 0.8), and takes
 * N = (3 * 1.25 * s / tol)^2 samples: 3 standard errors fit in tol with 25%
 * to spare. The test also checks that 3 standard errors measured on this run
 * fit in tol, so a stale s cannot pass silently. Under emulation tol is 4x
 * wider and N 16x smaller (the same 3 sigma).
 * Deterministic cases (zero variance) check to float rounding. */
#include "tscene.h"
#include "../src/render.h"

typedef v3 (*itg_fn)(struct itg_ctx *, const struct ray *);

static int emu;

static const struct { const char *name; itg_fn fn; } methods[] = {
	{ "path", itg_path }, { "path-bsdf", itg_path_bsdf }, { "distrib", itg_distrib },
	{ "path-nee", itg_path_nee },
};
enum { M_PATH = 1, M_BSDF = 2, M_DISTRIB = 4, M_NEE = 8 };

static void estimate(struct itg_ctx *c0, itg_fn fn, struct ray r, long n, double *mean, double *se)
{
	double s = 0.0, s2 = 0.0;
	for (long i = 0; i < n; i++) {
		struct itg_ctx c = *c0;
		c.pixel = 17;
		c.index = (uint32_t)i;
		c.dim = 2;
		v3 L = fn(&c, &r);
		s += L.x;
		s2 += (double)L.x * L.x;
	}
	*mean = s / n;
	double var = (s2 / n - *mean * *mean) * n / (n > 1 ? n - 1 : 1);
	*se = sqrt(fmax(var, 0.0) / n);
}

/* Runs every method in mask on ray r: per-sample relative std s (stated),
 * relative tolerance tol; N from the rule above. */
static void expect(const char *what, struct itg_ctx *c, int mask, struct ray r, double s, double tol_rel,
		   double want)
{
	if (emu)
		tol_rel *= 4.0;
	double q = 3.0 * 1.25 * s / tol_rel;
	/* at least 5000: rare events (roulette, lobe choices) need that many
	 * for the measured standard error itself to be trustworthy */
	long nn = (long)(q * q) + 16;
	if (s > 0.0 && nn < 5000)
		nn = 5000;
	double tol = tol_rel * want;
	for (int k = 0; k < (int)(sizeof methods / sizeof methods[0]); k++) {
		if (!(mask & (1 << k)))
			continue;
		double mean, se;
		estimate(c, methods[k].fn, r, nn, &mean, &se);
		if (getenv("T_VERBOSE"))
			printf("%-28s %-9s mean %.6f want %.6f se %.2e rel std %.3f N %ld\n", what, methods[k].name, mean,
			       want, se, se * sqrt((double)nn) / want, nn);
		T_CHECK(3.0 * se <= tol + 1e-7, "%s (%s): 3 sigma = %.3g > tol %.3g: N = %ld is too few", what,
			methods[k].name, 3.0 * se, tol, nn);
		T_NEAR(mean, want, tol, "%s (%s), N = %ld, se %.2g", what, methods[k].name, nn, se);
	}
}

static v3 V(float x, float y, float z) { return v3_make(x, y, z); }
static const v3 Z = { 0, 0, 0 };

/* The plane's radiance is the same in every direction: look at the target
 * point from a side where nothing is in the way. */
static struct ray at(float x, float y) { return tsc_ray(V(x + 3.0f, y + 0.5f, 0.7f), V(x, y, 0.0f)); }

static void sphere_light(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	tsc_shape(SHAPE_SPHERE, V(0, 0, 2), 1.0f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1)));
	tsc_end(&c, SMP_RANDOM, 1);
	/* s measured: 0.11 path, 0.04 distrib (cone sampling); 1.73 BSDF sampling
	 * (it hits the light with p ~ 0.25); 0.18 at r = 2 */
	expect("sphere light r=0", &c, M_PATH | M_NEE | M_DISTRIB, at(0, 0), 0.11, 0.005, 0.250000);
	expect("sphere light r=0", &c, M_BSDF, at(0, 0), 1.75, 0.01, 0.250000);
	expect("sphere light r=2", &c, M_PATH | M_NEE | M_DISTRIB, at(2, 0), 0.19, 0.005, 0.088388);
}

static void disk_light(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	tsc_shape(SHAPE_DISK, V(0, 0, 1), 1.0f, V(0, 0, -1), tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1)));
	tsc_end(&c, SMP_RANDOM, 2);
	/* s measured: 0.36/0.41 (path/distrib) on axis, 0.69/0.87 at x = 1, 1.0 BSDF */
	expect("disk light r=0", &c, M_PATH | M_NEE | M_DISTRIB, at(0, 0), 0.41, 0.005, 0.500000);
	expect("disk light x=1", &c, M_PATH | M_NEE | M_DISTRIB, at(1, 0), 0.87, 0.01, 0.276393);
	expect("disk light r=0", &c, M_BSDF, at(0, 0), 1.0, 0.01, 0.500000);
}

static void rect_light(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	/* unit square at z = 1 facing down (counter-clockwise seen from below) */
	int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1));
	tsc_quad(V(-0.5f, -0.5f, 1), V(-0.5f, 0.5f, 1), V(0.5f, 0.5f, 1), V(0.5f, -0.5f, 1), e);
	tsc_end(&c, SMP_RANDOM, 3);
	/* s measured: 0.18 centre, 0.55 at (1, 0.3), 1.78 BSDF */
	expect("rect light centre", &c, M_PATH | M_NEE | M_DISTRIB, at(0, 0), 0.185, 0.005, 0.239456);
	expect("rect light (1,0.3)", &c, M_PATH | M_NEE | M_DISTRIB, at(1, 0.3f), 0.56, 0.01, 0.078204);
	expect("rect light centre", &c, M_BSDF, at(0, 0), 1.8, 0.01, 0.239456);
}

static void sky(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(0.5f, 0.5f, 0.5f), Z, Z), 1000.0f);
	tsc.s.env = V(1, 1, 1);
	tsc_end(&c, SMP_RANDOM, 4);
	/* cosine sampling under a uniform sky: every sample is exactly rho */
	expect("uniform sky rho=0.5", &c, M_PATH | M_NEE | M_BSDF, at(0, 0), 0.0, 0.005, 0.500000);
}

static void point_lights(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	tsc_point(V(0, 0, 2), 100.0f);
	tsc_end(&c, SMP_RANDOM, 5);
	/* one point light: deterministic */
	expect("point light below", &c, M_PATH | M_NEE | M_DISTRIB, at(0, 0), 0.0, 0.005, 0.633257);
	expect("point light x=2", &c, M_PATH | M_NEE | M_DISTRIB, at(2, 0), 0.0, 0.005, 0.223890);

	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	tsc_point(V(0, 0, 2), 100.0f);
	tsc_point(V(3, 0, 2), 1.0f);
	tsc_end(&c, SMP_RANDOM, 6);
	/* all: deterministic; power (pmf 100/101 and 1/101): s 0.078; uniform
	 * (1/2 each): s 0.997 -- the same mean, 13x the noise */
	const double sd[3] = { 0.0, 0.08, 1.0 };
	const int order[3] = { LSEL_ALL, LSEL_POWER, LSEL_UNIFORM };
	for (int k = 0; k < 3; k++) {
		c.light_select = order[k];
		char what[64];
		snprintf(what, sizeof what, "light selection %s", order[k] == LSEL_ALL ? "all" : order[k] == LSEL_POWER ? "power" : "uniform");
		expect(what, &c, M_PATH | M_NEE | M_DISTRIB, at(0, 0), sd[k], order[k] == LSEL_UNIFORM ? 0.01 : 0.005, 0.634338);
	}
}

static void furnaces(void)
{
	struct itg_ctx c;
	/* closed: the inside of a two-sided emitting Lambertian sphere */
	const float rho[2] = { 0.5f, 0.8f };
	const double want[2] = { 2.0, 5.0 };
	/* s measured: 0.31/0.42 (path/bsdf, rho 0.5), 0.73/0.83 (rho 0.8), 0.28/0.37
	 * (depth 5): roulette and MIS weights only */
	const double sd[2] = { 0.42, 0.83 };
	for (int k = 0; k < 2; k++) {
		tsc_begin();
		int m = tsc_mat(MAT_DIFFUSE, v3_splat(rho[k]), Z, V(1, 1, 1));
		tsc.mats[m].twosided = 1;
		tsc_shape(SHAPE_SPHERE, Z, 1.0f, Z, m);
		tsc_end(&c, SMP_RANDOM, 7 + (uint32_t)k);
		char what[64];
		snprintf(what, sizeof what, "closed furnace rho=%.1f", rho[k]);
		expect(what, &c, M_PATH | M_BSDF, tsc_ray(V(0.1f, 0.2f, 0.0f), V(1, 0.3f, 0.2f)), sd[k], k ? 0.01 : 0.005, want[k]);
		if (k == 1) {
			/* at most 5 bounces: 1 + .8 + ... + .8^5 */
			c.max_depth = 5;
			expect("furnace depth 5 rho=0.8", &c, M_PATH | M_BSDF, tsc_ray(V(0.1f, 0.2f, 0.0f), V(1, 0.3f, 0.2f)),
			       0.37, 0.005, 3.689280);
		}
	}
	/* open: uniform environment L = 1 around convex objects */
	const struct { const char *name; int kind; float rho; double want; int mask; } obj[] = {
		{ "open furnace diffuse rho=1", MAT_DIFFUSE, 1.0f, 1.0, M_PATH | M_BSDF | M_NEE },
		{ "open furnace diffuse rho=0.5", MAT_DIFFUSE, 0.5f, 0.5, M_PATH | M_BSDF },
		{ "open furnace mirror", MAT_MIRROR, 1.0f, 1.0, M_PATH | M_BSDF | M_DISTRIB },
		{ "open furnace glass", MAT_GLASS, 1.0f, 1.0, M_PATH | M_BSDF | M_DISTRIB },
	};
	for (int k = 0; k < 4; k++) {
		tsc_begin();
		int m = tsc_mat(obj[k].kind, v3_splat(obj[k].rho), v3_splat(obj[k].rho), Z);
		tsc_shape(SHAPE_SPHERE, Z, 1.0f, Z, m);
		tsc.s.env = V(1, 1, 1);
		tsc_end(&c, SMP_RANDOM, 20 + (uint32_t)k);
		/* every sample is exactly the value, up to roulette in glass (s 0.065) */
		expect(obj[k].name, &c, obj[k].mask, tsc_ray(V(0.3f, 0.2f, 4.0f), V(0, 0, 0)), 0.07, 0.005, obj[k].want);
	}
}

static void glass_and_mirror(void)
{
	struct itg_ctx c;
	tsc_begin();
	int g = tsc_mat(MAT_GLASS, Z, V(1, 1, 1), Z);
	float H = 50.0f;
	/* slab 0 <= z <= 0.1: top face up, bottom face down (outward normals) */
	tsc_quad(V(-H, -H, 0.1f), V(H, -H, 0.1f), V(H, H, 0.1f), V(-H, H, 0.1f), g);
	tsc_quad(V(-H, -H, 0), V(-H, H, 0), V(H, H, 0), V(H, -H, 0), g);
	tsc_quad(V(-H, -H, -1), V(H, -H, -1), V(H, H, -1), V(-H, H, -1), tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1)));
	tsc_end(&c, SMP_RANDOM, 30);
	/* each sample is 0 or 1 (Fresnel choices), p = 0.923: s = sqrt((1-p)/p) = 0.29 */
	expect("glass slab", &c, M_PATH | M_BSDF | M_DISTRIB, tsc_ray(V(0, 0, 1), V(0, 0, 0)), 0.29, 0.005, 0.923077);

	tsc_begin();
	int mi = tsc_mat(MAT_MIRROR, Z, V(1, 1, 1), Z);
	tsc_floor(mi, 10.0f);
	tsc_quad(V(-1, -1, 2), V(-1, 1, 2), V(1, 1, 2), V(1, -1, 2), tsc_mat(MAT_DIFFUSE, Z, Z, V(0.7f, 0.7f, 0.7f)));
	tsc_end(&c, SMP_RANDOM, 31);
	struct ray r = tsc_ray(V(0.2f, 0.1f, 1), V(0, 0, 0));
	int bad = 0;
	for (int k = 0; k < 3; k++)
		for (uint32_t i = 0; i < 16; i++) {
			struct itg_ctx cc = c;
			cc.index = i;
			cc.dim = 2;
			if (methods[k].fn(&cc, &r).x != 0.7f)
				bad++;
		}
	T_CHECK(bad == 0, "mirror: the emitter seen in it is not exactly L (%d samples)", bad);
}

/* Form factors by their radiance: a unit square receiver (rho = 1) under a
 * unit square emitter (L = 1) has mean outgoing radiance F(receiver ->
 * emitter) (E = pi L F, L_out = rho E / pi), and with equal areas F is the
 * same both ways. The patch mean is estimated with the target point drawn
 * uniformly over the receiver (dims 0,1; the integrators start at 2), so
 * each sample is an unbiased draw of the patch mean. */
static void estimate_patch(struct itg_ctx *c0, itg_fn fn, long n, double *mean, double *se)
{
	double s = 0.0, s2 = 0.0;
	for (long i = 0; i < n; i++) {
		struct itg_ctx c = *c0;
		c.pixel = 23;
		c.index = (uint32_t)i;
		c.dim = 0;
		float x = itg_next(&c), y = itg_next(&c);
		struct ray r = tsc_ray(V(x + 2.0f, y, 0.5f), V(x, y, 0.0f));
		v3 L = fn(&c, &r);
		s += L.x;
		s2 += (double)L.x * L.x;
	}
	*mean = s / n;
	*se = sqrt(fmax(0.0, (s2 / n - *mean * *mean) / (n - 1)));
}

static void form_factors(void)
{
	struct itg_ctx c;
	const double want[2] = { 0.199825, 0.200044 };
	for (int k = 0; k < 2; k++) {
		tsc_begin();
		tsc_quad(V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z));
		int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1));
		if (k == 0)   /* parallel, gap 1, facing down */
			tsc_quad(V(0, 0, 1), V(0, 1, 1), V(1, 1, 1), V(1, 0, 1), e);
		else          /* perpendicular, sharing the edge x = 0, facing +x */
			tsc_quad(V(0, 0, 0), V(0, 1, 0), V(0, 1, 1), V(0, 0, 1), e);
		tsc_end(&c, SMP_RANDOM, 60 + (uint32_t)k);
		/* s measured: parallel 0.33/0.35 (path/distrib): tol 0.5%.
		 * Perpendicular: the points near the shared edge see the emitter
		 * at 1/d^2, which light sampling alone (distrib) samples with an
		 * unbounded variance (s ~ 19 and growing with N), BSDF sampling alone
		 * with s 2.0: only the MIS path tracer (s 1.21) runs, tol 1%. */
		double s = k ? 1.25 : 0.36, tol = (k ? 0.01 : 0.005) * (emu ? 4.0 : 1.0);
		double q = 3.0 * 1.25 * s / tol;
		long n = (long)(q * q) + 16;
		const int use[2][2] = { { 0, 2 }, { 0, -1 } };
		for (int jj = 0; jj < 2 && use[k][jj] >= 0; jj++) {
			int j = use[k][jj];
			double m, se;
			estimate_patch(&c, methods[j].fn, n, &m, &se);
			if (getenv("T_VERBOSE"))
				printf("form factor %s %-8s mean %.6f se %.2e rel std %.3f N %ld\n", k ? "perp" : "parallel",
				       methods[j].name, m, se, se * sqrt((double)n) / want[k], n);
			T_CHECK(3.0 * se <= tol * want[k], "form factor %d (%s): 3 sigma %.3g > tol", k, methods[j].name, 3 * se);
			T_NEAR(m, want[k], tol * want[k], "form factor %s (%s)", k ? "perpendicular" : "parallel",
			       methods[j].name);
		}
	}
}

/* Estimators that must agree where no closed form is at hand: MIS with
 * glossy lobes against BSDF sampling alone and against distribution ray
 * tracing (light sampling for kd, lobe sampling for ks), direct light only
 * (max_depth 1) so all three estimate the same integral; and the three
 * light-selection strategies on area lights of very different power (the
 * pmf enters the MIS weights). Each pair within 4 combined sigma; the
 * sample counts keep sigma under 1% so a real bias of a few % shows. */
static void agree(const char *what, double a, double sa, double b, double sb)
{
	double s = sqrt(sa * sa + sb * sb);
	T_CHECK(fabs(a - b) <= 4.0 * s, "%s: %.5f vs %.5f differ by %.1f sigma", what, a, b, fabs(a - b) / s);
	T_CHECK(b > 0.0 && s <= 0.01 * b * (emu ? 4.0 : 1.0), "%s: sigma %.3g too large (or value %g) to test anything", what, s, b);
}

static void glossy_mis(void)
{
	struct itg_ctx c;
	const float ex[2] = { 50.0f, 0.0f }, ro[2] = { 0.0f, 0.15f };
	for (int k = 0; k < 2; k++) {
		tsc_begin();
		int g = tsc_mat(MAT_GLOSSY, V(0.2f, 0.2f, 0.2f), V(0.7f, 0.7f, 0.7f), Z);
		tsc.mats[g].exponent = ex[k];
		tsc.mats[g].roughness = ro[k];
		tsc_floor(g, 100.0f);
		tsc_shape(SHAPE_SPHERE, V(-1.0f, 0, 1.5f), 0.3f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(5, 5, 5)));
		tsc_shape(SHAPE_SPHERE, V(2.5f, 1.5f, 2.5f), 1.0f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(0.5f, 0.5f, 0.5f)));
		tsc_end(&c, SMP_RANDOM, 40 + (uint32_t)k);
		c.max_depth = 1;
		/* looking at the floor near the mirror direction of the small light */
		struct ray r = tsc_ray(V(1.0f, 0.1f, 1.5f), V(0.05f, 0.0f, 0.0f));
		long n = emu ? 20000 : 300000;
		double m[3], se[3];
		for (int j = 0; j < 3; j++)
			estimate(&c, methods[j].fn, r, n, &m[j], &se[j]);
		if (getenv("T_VERBOSE"))
			printf("glossy %s: path %.5f+-%.5f bsdf %.5f+-%.5f distrib %.5f+-%.5f\n", k ? "beckmann" : "phong",
			       m[0], se[0], m[1], se[1], m[2], se[2]);
		agree(k ? "Beckmann: MIS vs BSDF sampling" : "Phong: MIS vs BSDF sampling", m[0], se[0], m[1], se[1]);
		agree(k ? "Beckmann: MIS vs distrib" : "Phong: MIS vs distrib", m[0], se[0], m[2], se[2]);
	}
}

static void selection_area(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(0.8f, 0.8f, 0.8f), Z, Z), 100.0f);
	tsc_shape(SHAPE_SPHERE, V(0, 0, 2), 0.5f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(10, 10, 10)));
	tsc_shape(SHAPE_SPHERE, V(2, 1, 1), 0.2f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(2, 2, 2)));
	int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(0.3f, 0.3f, 0.3f));
	tsc_quad(V(-2, -2, 3), V(-2, 2, 3), V(2, 2, 3), V(2, -2, 3), e);
	tsc_end(&c, SMP_RANDOM, 50);
	struct ray r = at(0.3f, 0.2f);
	long n = emu ? 10000 : 100000;
	double m[3], se[3];
	const int order[3] = { LSEL_ALL, LSEL_POWER, LSEL_UNIFORM };
	for (int j = 0; j < 3; j++) {
		c.light_select = order[j];
		estimate(&c, itg_path, r, n, &m[j], &se[j]);
	}
	if (getenv("T_VERBOSE"))
		printf("selection, area lights: all %.5f+-%.5f power %.5f+-%.5f uniform %.5f+-%.5f\n", m[0], se[0], m[1],
		       se[1], m[2], se[2]);
	agree("area lights: power vs all", m[1], se[1], m[0], se[0]);
	agree("area lights: uniform vs all", m[2], se[2], m[0], se[0]);
}

/* Error against sample count on a fixed pixel set: direct light from the
 * disk (distrib, LSEL_ALL: two sample dimensions, a smooth integrand over
 * the disk) at P pixels, each its own scramble or random stream; the slope
 * of log RMSE over N = 16..1024. Random must give -1/2; Sobol, smooth 2D
 * integrand, about -1 or steeper. With P = 32 the RMSE at each N is good to
 * ~1/sqrt(2P) = 12.5%, the slope (fit over ln 64 = 4.2) to about +-0.06;
 * the bounds leave 2-3x that. */
static double render_slope(int sampler, int P)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(1, 1, 1), Z, Z), 100.0f);
	tsc_shape(SHAPE_DISK, V(0, 0, 1), 1.0f, V(0, 0, -1), tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1)));
	tsc_end(&c, sampler, 5);
	c.light_select = LSEL_ALL;
	struct ray r = at(1, 0);
	double lx[4], ly[4];
	for (int q = 0; q < 4; q++) {
		uint32_t n = 16u << (2 * q);
		smp_init(&tsc.smp, sampler, 5, n);
		double se = 0.0;
		for (int p = 0; p < P; p++) {
			double sum = 0.0;
			for (uint32_t i = 0; i < n; i++) {
				struct itg_ctx cc = c;
				cc.pixel = (uint32_t)p;
				cc.index = i;
				cc.dim = 2;
				sum += itg_distrib(&cc, &r).x;
			}
			double e = sum / n - 0.276393;
			se += e * e;
		}
		lx[q] = log((double)n);
		ly[q] = 0.5 * log(se / P);
	}
	return t_slope(lx, ly, 4);
}

static void convergence(void)
{
	int P = emu ? 12 : 32;
	double sr = render_slope(SMP_RANDOM, P), ss = render_slope(SMP_SOBOL, P);
	if (getenv("T_VERBOSE"))
		printf("disk light, error slopes: random %.3f sobol %.3f\n", sr, ss);
	T_NEAR(sr, -0.5, emu ? 0.3 : 0.15, "random sampler: error must fall as N^-1/2 (slope %.3f)", sr);
	T_CHECK(ss < -0.85, "sobol sampler: error slope %.3f, want about -1 or steeper", ss);
}

/* The same seed gives the same bits, twice; a different seed does not. */
static void reproducible(void)
{
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(0.6f, 0.6f, 0.6f), Z, Z), 10.0f);
	tsc_shape(SHAPE_SPHERE, V(0, 0, 2), 1.0f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(1, 1, 1)));
	tsc_shape(SHAPE_SPHERE, V(1, 1, 0.5f), 0.5f, Z, tsc_mat(MAT_GLOSSY, V(0.3f, 0.3f, 0.3f), V(0.5f, 0.5f, 0.5f), Z));
	tsc.mats[2].roughness = 0.2f;
	tsc_end(&c, SMP_SOBOL, 77);
	int diff = 0;
	for (int k = 0; k < 3; k++)
		for (uint32_t i = 0; i < 64; i++) {
			struct itg_ctx a = c, b = c;
			a.index = b.index = i;
			a.dim = b.dim = 2;
			struct ray r = at(0.3f, 0.4f);
			v3 la = methods[k].fn(&a, &r), lb = methods[k].fn(&b, &r);
			diff += memcmp(&la, &lb, sizeof la) != 0;
		}
	T_CHECK(diff == 0, "same seed: %d samples differ", diff);
}

/* Path tracing in batches (the wavefront the render loop uses, its bounce
 * and shadow rays traced as streams) gives each sample the bits of the
 * sample traced alone, and counts the same rays: area and point lights,
 * glossy, mirror and diffuse surfaces, every light selection, with and
 * without NEE, more shadow rays than one queue holds. */
static struct itg_ctx sample_ctx(const struct itg_ctx *c, int light_select, int i)
{
	struct itg_ctx x = *c;
	x.light_select = light_select;
	x.max_depth = 8;
	x.pixel = (uint32_t)(i / 7);
	x.index = (uint32_t)(i % 7);
	x.dim = 2;
	return x;
}

static void batch_matches_single(void)
{
	enum { N = 1500 };
	static struct itg_ctx cs[N];
	static struct ray rs[N];
	static v3 lb[N];
	struct itg_ctx c;
	tsc_begin();
	tsc_floor(tsc_mat(MAT_DIFFUSE, V(0.7f, 0.7f, 0.7f), Z, Z), 50.0f);
	int e = tsc_mat(MAT_DIFFUSE, Z, Z, V(4, 4, 4));
	tsc_quad(V(-1, -1, 3), V(-1, 1, 3), V(1, 1, 3), V(1, -1, 3), e);
	tsc_shape(SHAPE_SPHERE, V(1.5f, 0, 0.6f), 0.6f, Z, tsc_mat(MAT_MIRROR, V(0.9f, 0.9f, 0.9f), Z, Z));
	tsc_shape(SHAPE_SPHERE, V(-1.2f, 0.5f, 0.5f), 0.5f, Z, tsc_mat(MAT_GLOSSY, V(0.3f, 0.3f, 0.3f), V(0.5f, 0.5f, 0.5f), Z));
	tsc.mats[3].roughness = 0.3f;
	tsc_shape(SHAPE_SPHERE, V(0, 2, 2), 0.2f, Z, tsc_mat(MAT_DIFFUSE, Z, Z, V(20, 18, 15)));
	tsc_end(&c, SMP_SOBOL, 9);
	const int sel[3] = { LSEL_ALL, LSEL_POWER, LSEL_UNIFORM };
	int diff = 0, rays_differ = 0;
	uint64_t traced = 0;
	for (int k = 0; k < 4; k++) {
		itg_fn one = k == 3 ? itg_path_bsdf : itg_path;
		itg_batch_fn many = k == 3 ? itg_path_bsdf_batch : itg_path_batch;
		for (int i = 0; i < N; i++) {
			cs[i] = sample_ctx(&c, sel[k % 3], i);
			float a = 0.37f * (float)i, rr = 0.2f + 2.5f * (float)(i % 97) / 97.0f;
			rs[i] = tsc_ray(V(0.3f, -4.0f, 2.5f), V(rr * cosf(a), rr * sinf(a), 0.0f));
		}
		for (int b = 0; b < N; b += ITG_BATCH)
			many(cs + b, rs + b, NULL, N - b < ITG_BATCH ? N - b : ITG_BATCH, lb + b);
		for (int i = 0; i < N; i++) {
			struct itg_ctx one_c = sample_ctx(&c, sel[k % 3], i);
			v3 l1 = one(&one_c, &rs[i]);
			diff += memcmp(&l1, &lb[i], sizeof l1) != 0;
			rays_differ += one_c.rays != cs[i].rays || one_c.dim != cs[i].dim;
			traced += cs[i].rays;
		}
	}
	T_CHECK(diff == 0, "batched path tracing: %d of %d samples differ from the sample traced alone", diff, 4 * N);
	T_CHECK(rays_differ == 0, "batched path tracing: %d samples count other rays or dimensions", rays_differ);
	T_CHECK(traced > 8u * N, "the batches traced %llu rays: too few to have tested much",
		(unsigned long long)traced);
}

int main(void)
{
	emu = t_emulated();
	batch_matches_single();
	sphere_light();
	disk_light();
	rect_light();
	sky();
	point_lights();
	furnaces();
	glass_and_mirror();
	form_factors();
	glossy_mis();
	selection_area();
	convergence();
	reproducible();
	return t_done();
}
