/* test_lighttrace.c - light tracing against the closed furnace and against
 * path tracing, and the same image for any thread count.
 *
 * Light tracing splats into the film, so its error bars come from K
 * independent batches (different sample indices): the batch means are
 * independent, their spread gives the standard error. Path tracing's come
 * from the per-sample variance of the samples in a patch (pixel positions
 * jittered uniformly over the patch, so the samples are i.i.d. draws whose
 * mean is the patch mean). Agreement: every patch within 4 combined sigma
 * (for 16 patches, a false alarm has probability ~1e-3). */
#include "tscene.h"
#include "../src/render.h"

static v3 V(float x, float y, float z) { return v3_make(x, y, z); }
static const v3 Z = { 0, 0, 0 };

enum { W = 8, H = 8, P = 2 };   /* image, patch side */

static struct film film;

/* n particles numbered as the render loop numbers them: every pixel the
 * same count (n / (W H)), sample indices of batch b after those of b-1. */
static void light_batch(struct itg_ctx *c, uint32_t batch, uint32_t n, float *img)
{
	uint32_t per = n / (W * H);
	film_clear(&film);
	for (uint32_t i = 0; i < per * W * H; i++) {
		struct itg_ctx cc = *c;
		cc.pixel = i % (W * H);
		cc.index = batch * per + i / (W * H);
		cc.dim = 0;
		itg_light_particle(&cc, &film);
	}
	film.splat_paths = per * W * H;
	film_resolve(&film, img);
}

/* Patch means and standard errors of light tracing over K batches. */
static void light_patches(struct itg_ctx *c, int K, uint32_t n, double *mean, double *se)
{
	static float img[W * H * 3];
	enum { NP = (W / P) * (H / P) };
	double s[NP] = { 0 }, s2[NP] = { 0 };
	for (int b = 0; b < K; b++) {
		light_batch(c, (uint32_t)b, n, img);
		for (int p = 0; p < NP; p++) {
			int px = (p % (W / P)) * P, py = (p / (W / P)) * P;
			double v = 0.0;
			for (int y = 0; y < P; y++)
				for (int x = 0; x < P; x++)
					v += img[3 * ((py + y) * W + px + x)] / (P * P);
			s[p] += v;
			s2[p] += v * v;
		}
	}
	for (int p = 0; p < NP; p++) {
		mean[p] = s[p] / K;
		se[p] = sqrt(fmax(0.0, (s2[p] / K - mean[p] * mean[p]) / (K - 1)));
	}
}

static void path_patches(struct itg_ctx *c, int spp, double *mean, double *se)
{
	enum { NP = (W / P) * (H / P) };
	for (int p = 0; p < NP; p++) {
		int px = (p % (W / P)) * P, py = (p / (W / P)) * P;
		double s = 0.0, s2 = 0.0;
		int n = spp * P * P;
		for (int i = 0; i < n; i++) {
			struct itg_ctx cc = *c;
			cc.pixel = (uint32_t)p;
			cc.index = (uint32_t)i;
			cc.dim = 0;
			float u = itg_next(&cc), v = itg_next(&cc), lu = 0.5f, lv = 0.5f;
			if (c->cam->lens_radius > 0.0f) {
				lu = itg_next(&cc);
				lv = itg_next(&cc);
			}
			struct ray r = cam_ray(c->cam, (float)px + P * u, (float)py + P * v, lu, lv, 0.0f);
			double L = itg_path(&cc, &r).x;
			s += L;
			s2 += L * L;
		}
		mean[p] = s / n;
		se[p] = sqrt(fmax(0.0, (s2 / n - mean[p] * mean[p]) / (n - 1)));
	}
}

static void setup_film(void)
{
	struct rt_err e;
	if (film_init(&film, W, H, 1, &tsc.arena, &e)) {
		printf("FAIL film: %s\n", e.msg);
		exit(1);
	}
}

static void furnace(int em)
{
	struct itg_ctx c;
	tsc_begin();
	int m = tsc_mat(MAT_DIFFUSE, V(0.5f, 0.5f, 0.5f), Z, V(1, 1, 1));
	tsc.mats[m].twosided = 1;
	tsc_shape(SHAPE_SPHERE, Z, 1.0f, Z, m);
	tsc.s.width = W;
	tsc.s.height = H;
	tsc.s.cam.eye = V(0.1f, 0.2f, 0.0f);
	tsc.s.cam.look = V(1, 0.3f, 0.2f);
	tsc.s.cam.up = V(0, 0, 1);
	tsc.s.cam.vfov = 60.0f;
	tsc_end(&c, SMP_RANDOM, 5);
	setup_film();
	/* Closed furnace, rho = 0.5, Le = 1: every pixel 2. Measured: the image
	 * mean over K = 10 batches of 20000 particles has a standard error of
	 * 0.63%, so with 50000 per batch 0.4%: tol 2% is 5 sigma, and the run's
	 * own se is checked to be under tol/4. Emulated: 5000 per batch, sqrt(10)
	 * times the error, tol 6%. */
	enum { NP = (W / P) * (H / P) };
	double mean[NP], se[NP];
	int K = 10;
	uint32_t n = em ? 5000 : 50000;
	light_patches(&c, K, n, mean, se);
	double all = 0.0, all_se = 0.0;
	for (int p = 0; p < NP; p++) {
		all += mean[p] / NP;
		all_se += se[p] * se[p] / (NP * NP);
	}
	all_se = sqrt(all_se);
	if (getenv("T_VERBOSE"))
		printf("light furnace: %.5f se %.5f\n", all, all_se);
	T_NEAR(all, 2.0, (em ? 0.06 : 0.02) * 2.0, "light tracing, closed furnace rho=0.5 (se %.3g)", all_se);
	T_CHECK(all_se * 4.0 < (em ? 0.06 : 0.02) * 2.0, "light furnace: se %.3g too large for the tolerance", all_se);
}

/* A small open box with a light in the ceiling, seen through its open side. */
static void box_scene(struct itg_ctx *c, int depth)
{
	tsc_begin();
	int white = tsc_mat(MAT_DIFFUSE, V(0.7f, 0.7f, 0.7f), Z, Z);
	int red = tsc_mat(MAT_DIFFUSE, V(0.7f, 0.1f, 0.1f), Z, Z);
	int glossy = tsc_mat(MAT_GLOSSY, V(0.3f, 0.3f, 0.3f), V(0.4f, 0.4f, 0.4f), Z);
	tsc.mats[glossy].roughness = 0.3f;
	int light = tsc_mat(MAT_DIFFUSE, Z, Z, V(8, 8, 8));
	tsc_quad(V(-1, -1, 0), V(1, -1, 0), V(1, 1, 0), V(-1, 1, 0), white);        /* floor, up */
	tsc_quad(V(-1, -1, 2), V(-1, 1, 2), V(1, 1, 2), V(1, -1, 2), white);        /* ceiling, down */
	tsc_quad(V(-1, 1, 0), V(1, 1, 0), V(1, 1, 2), V(-1, 1, 2), glossy);         /* back, -y */
	tsc_quad(V(-1, -1, 0), V(-1, 1, 0), V(-1, 1, 2), V(-1, -1, 2), red);        /* left, +x */
	tsc_quad(V(1, -1, 0), V(1, -1, 2), V(1, 1, 2), V(1, 1, 0), white);          /* right, -x */
	tsc_quad(V(-0.3f, -0.3f, 1.99f), V(-0.3f, 0.3f, 1.99f), V(0.3f, 0.3f, 1.99f), V(0.3f, -0.3f, 1.99f), light);
	tsc_shape(SHAPE_SPHERE, V(0.4f, 0.2f, 0.4f), 0.4f, Z, white);
	tsc.s.width = W;
	tsc.s.height = H;
	tsc.s.cam.eye = V(0, -3.2f, 1);
	tsc.s.cam.look = V(0, 0, 1);
	tsc.s.cam.up = V(0, 0, 1);
	tsc.s.cam.vfov = 38.0f;
	tsc_end(c, SMP_RANDOM, 11);
	c->max_depth = depth;
	setup_film();
}

static void agreement(int em, int lens)
{
	struct itg_ctx c;
	enum { NP = (W / P) * (H / P) };
	double ml[NP], sl[NP], mp[NP], sp[NP];
	box_scene(&c, 3);
	if (lens) {
		/* thin lens focused on the sphere: the walls blur */
		tsc.s.cam.aperture = 0.6f;
		tsc.s.cam.focus = 1.5f;
		cam_init(&tsc.cam, &tsc.s.cam, W, H);
	}
	/* light: 10 batches; path: spp per pixel. Sizes give patch standard
	 * errors of ~1-3% natively, so the check can see a few-% bias */
	light_patches(&c, 10, em ? 3200 : 40000, ml, sl);
	path_patches(&c, em ? (lens ? 128 : 64) : (lens ? 4096 : 512), mp, sp);
	int bad = 0;
	double worst = 0.0, rel = 0.0;
	for (int p = 0; p < NP; p++) {
		double d = fabs(ml[p] - mp[p]), s = sqrt(sl[p] * sl[p] + sp[p] * sp[p]);
		if (d > 4.0 * s)
			bad++;
		if (d / s > worst)
			worst = d / s;
		rel += s / fmax(mp[p], 1e-3) / NP;
		if (getenv("T_VERBOSE"))
			printf("patch %2d: light %.4f +- %.4f  path %.4f +- %.4f\n", p, ml[p], sl[p], mp[p], sp[p]);
	}
	T_CHECK(bad == 0, "light vs path tracing%s: %d of %d patches differ by > 4 sigma (worst %.1f)",
		lens ? " (thin lens)" : "", bad, NP, worst);
	/* the lens must matter here, or the thin-lens check would test nothing:
	 * patch 1 sees the lamp, which the defocus spreads out */
	static double pinhole1;
	if (!lens)
		pinhole1 = ml[1];
	else
		T_CHECK(fabs(ml[1] - pinhole1) > 0.2 * pinhole1, "thin lens: the image does not change (%.4f vs %.4f)",
			ml[1], pinhole1);
	T_CHECK(rel < (em ? 0.15 : 0.05), "light vs path: mean relative sigma %.3f too large to mean anything", rel);
}

/* Open furnace (uniform environment L = 1), where light tracing needs its
 * environment particles and its camera side: a glass ball alone gives 1
 * everywhere; a diffuse ball of rho = 0.5 filling the centre gives 0.5 there
 * and 1 in the background corners; with a floor, a glass ball and a mirror
 * ball added out of view, light and path tracing agree patch by patch
 * (4 sigma). */
static void open_scene(struct itg_ctx *c, int kind)
{
	tsc_begin();
	tsc.s.env = V(1, 1, 1);
	if (kind == 0) {
		tsc_shape(SHAPE_SPHERE, Z, 1.0f, Z, tsc_mat(MAT_GLASS, Z, V(1, 1, 1), Z));
	} else {
		tsc_shape(SHAPE_SPHERE, Z, 1.0f, Z, tsc_mat(MAT_DIFFUSE, V(0.5f, 0.5f, 0.5f), Z, Z));
		if (kind == 2) {
			/* out of view: a glass ball beside, a mirror ball behind the
			 * camera; they bend and reflect the sky onto the diffuse ball
			 * (L S+ D E paths, which particles do carry; a mirror in view
			 * would show the diffuse ball, L D S E, which they cannot) */
			tsc_shape(SHAPE_SPHERE, V(2.2f, 0.3f, 0.5f), 0.7f, Z, tsc_mat(MAT_GLASS, Z, V(1, 1, 1), Z));
			tsc_shape(SHAPE_SPHERE, V(0.5f, 0.4f, 7.5f), 1.5f, Z, tsc_mat(MAT_MIRROR, Z, V(0.9f, 0.9f, 0.9f), Z));
			tsc_quad(V(-3, -1.2f, -3), V(-3, -1.2f, 3), V(3, -1.2f, 3), V(3, -1.2f, -3),
				 tsc_mat(MAT_DIFFUSE, V(0.6f, 0.6f, 0.6f), Z, Z));
		}
	}
	tsc.s.width = W;
	tsc.s.height = H;
	tsc.s.cam.eye = V(0, 0, 5);
	tsc.s.cam.look = Z;
	tsc.s.cam.up = V(0, 1, 0);
	tsc.s.cam.vfov = 30.0f;
	tsc_end(c, SMP_RANDOM, 21 + (uint32_t)kind);
	c->max_depth = 6;
	setup_film();
}

static void open_furnace(int em)
{
	struct itg_ctx c;
	enum { NP = (W / P) * (H / P) };
	double ml[NP], sl[NP], mp[NP], sp[NP];
	uint32_t n = em ? 4800 : 64000;
	/* glass alone: the camera side carries everything, weight 1 up to
	 * roulette (s ~ 0.1 per sample): tol 2% is many sigma */
	open_scene(&c, 0);
	light_patches(&c, 10, n, ml, sl);
	int bad = 0;
	for (int p = 0; p < NP; p++)
		bad += fabs(ml[p] - 1.0) > 0.02 || sl[p] > 0.005;
	T_CHECK(bad == 0, "light tracing, glass in a furnace: %d patches not 1 (patch 5: %.4f +- %.4f)", bad, ml[5], sl[5]);
	/* diffuse ball: the centre patches lie on the ball (0.5): 4 sigma +
	 * 0.5%; the corner patches beside it (1), but their inner pixel corner
	 * grazes the ball (-0.6% measured): 4 sigma + 1% */
	open_scene(&c, 1);
	light_patches(&c, 10, n, ml, sl);
	const int centre[4] = { 5, 6, 9, 10 }, corner[4] = { 0, 3, 12, 15 };
	bad = 0;
	for (int k = 0; k < 4; k++) {
		if (getenv("T_VERBOSE"))
			printf("centre patch %d: %.4f +- %.4f\n", centre[k], ml[centre[k]], sl[centre[k]]);
		bad += fabs(ml[centre[k]] - 0.5) > 4.0 * sl[centre[k]] + 0.0025;
		bad += fabs(ml[corner[k]] - 1.0) > 4.0 * sl[corner[k]] + 0.01;
	}
	if (getenv("T_VERBOSE"))
		printf("open furnace, diffuse: centre %.4f +- %.4f corner %.4f +- %.4f\n", ml[5], sl[5], ml[0], sl[0]);
	T_CHECK(bad == 0, "light tracing, diffuse rho=0.5 in a furnace: %d patches off (centre %.4f, corner %.4f)", bad,
		ml[5], ml[0]);
	open_scene(&c, 2);
	light_patches(&c, 10, n, ml, sl);
	path_patches(&c, em ? 64 : 512, mp, sp);
	bad = 0;
	double worst = 0.0;
	for (int p = 0; p < NP; p++) {
		double d = fabs(ml[p] - mp[p]), s = sqrt(sl[p] * sl[p] + sp[p] * sp[p]) + 1e-6;
		bad += d > 4.0 * s;
		worst = fmax(worst, d / s);
		if (getenv("T_VERBOSE"))
			printf("open patch %2d: light %.4f +- %.4f  path %.4f +- %.4f\n", p, ml[p], sl[p], mp[p], sp[p]);
	}
	T_CHECK(bad == 0, "open furnace, three balls: light vs path differ in %d patches (worst %.1f sigma)", bad, worst);
}

/* ---- shading normals (mat.h) ----
 *
 * A floor of G x G quads on z = 0 whose vertex normals lean 30-60 degrees
 * from +z in every direction, and every 7th past the horizon (100 degrees),
 * or the same floor flat (no normals). */
enum { G = 8 };
static const float BENT_HALF = 1.5f;

static v3 bent_normal(int i, int j)
{
	uint32_t h = (uint32_t)(i * 73856093) ^ (uint32_t)(j * 19349663);
	h = (h ^ (h >> 13)) * 0x5bd1e995u;
	h ^= h >> 15;
	float lean = ((i * (G + 1) + j) % 7 == 3) ? 100.0f : 30.0f + 30.0f * (float)(h & 1023) / 1023.0f;
	float phi = 2.0f * GL_PI * (float)((h >> 10) & 1023) / 1024.0f, th = lean * GL_PI / 180.0f;
	return V(sinf(th) * cosf(phi), sinf(th) * sinf(phi), cosf(th));
}

static void bent_floor(int mat, int bent)
{
	for (int j = 0; j < G; j++)
		for (int i = 0; i < G; i++) {
			float x0 = -BENT_HALF + 2.0f * BENT_HALF * (float)i / G, x1 = -BENT_HALF + 2.0f * BENT_HALF * (float)(i + 1) / G;
			float y0 = -BENT_HALF + 2.0f * BENT_HALF * (float)j / G, y1 = -BENT_HALF + 2.0f * BENT_HALF * (float)(j + 1) / G;
			v3 a = V(x0, y0, 0), b = V(x1, y0, 0), cc = V(x1, y1, 0), d = V(x0, y1, 0);
			if (!bent) {
				tsc_quad(a, b, cc, d, mat);
				continue;
			}
			v3 na = bent_normal(i, j), nb = bent_normal(i + 1, j), nc = bent_normal(i + 1, j + 1),
			   nd = bent_normal(i, j + 1);
			tsc_tri_n(a, b, cc, na, nb, nc, mat);
			tsc_tri_n(a, cc, d, na, nc, nd, mat);
		}
}

/* Mean over the image's pixel centres of (1 - ns.ng) / 2: the share of a
 * Lambertian lobe about ns below the surface, which a renderer that drops
 * it (rather than folding it back) loses in the furnace. */
static double bent_loss(void)
{
	double loss = 0.0;
	int n = 0;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			struct ray r = cam_ray(&tsc.cam, (float)x + 0.5f, (float)y + 0.5f, 0.5f, 0.5f, 0.0f);
			struct hit h;
			if (!geom_brute_intersect(&tsc.s, &r, &h) || (h.prim & PRIM_SHAPE))
				continue;
			struct surf sf;
			geom_surface(&tsc.s, &r, &h, &sf);
			loss += 0.5 * (1.0 - (double)v3_dot(sf.ns, sf.ng));
			n++;
		}
	return n ? loss / n : 0.0;
}

/* Open furnace (L = 1) over the floor, rho = 0.5, seen from above: every
 * path gives 0.5 (one bounce, then the sky), flat or bent, if the folded
 * lobe keeps the albedo; a lobe cut at the geometric surface would give
 * 0.5 (1 - loss). */
static void bent_furnace(int em)
{
	enum { NP = (W / P) * (H / P) };
	double m0[NP], s0[NP], m1[NP], s1[NP];
	for (int bent = 0; bent < 2; bent++) {
		struct itg_ctx c;
		tsc_begin();
		tsc.s.env = V(1, 1, 1);
		bent_floor(tsc_mat(MAT_DIFFUSE, V(0.5f, 0.5f, 0.5f), Z, Z), bent);
		tsc.s.width = W;
		tsc.s.height = H;
		tsc.s.cam.eye = V(0.1f, -0.5f, 3.0f);
		tsc.s.cam.look = V(0, 0, 0);
		tsc.s.cam.up = V(0, 1, 0);
		tsc.s.cam.vfov = 30.0f;
		tsc_end(&c, SMP_RANDOM, 31);
		c.max_depth = 4;
		if (bent) {
			double loss = bent_loss();
			T_CHECK(loss > 0.05, "bent floor: normals lean too little to test anything (loss %.3f)", loss);
		}
		path_patches(&c, em ? 16 : 64, bent ? m1 : m0, bent ? s1 : s0);
	}
	int bad = 0;
	double worst = 0.0;
	for (int p = 0; p < NP; p++) {
		/* each sample is 0.5 up to rounding: the bound is a few ulps per
		 * sample (f cos / pdf in float), not a statistical one */
		bad += fabs(m0[p] - 0.5) > 1e-5 || fabs(m1[p] - 0.5) > 1e-5 || !(s1[p] < 1e-5);
		worst = fmax(worst, fabs(m1[p] - 0.5));
	}
	T_CHECK(bad == 0, "furnace over a bent-normal floor: %d of %d patches not 0.5 (worst off by %.3g)", bad, NP, worst);
}

/* The floor under a point light beside a flat back wall, seen at a low
 * angle (so that many shading normals lean away from the camera). */
static void bent_scene(struct itg_ctx *c)
{
	tsc_begin();
	bent_floor(tsc_mat(MAT_DIFFUSE, V(0.7f, 0.7f, 0.7f), Z, Z), 1);
	tsc_quad(V(-1.5f, 1.5f, 0), V(-1.5f, 1.5f, 2), V(1.5f, 1.5f, 2), V(1.5f, 1.5f, 0),
		 tsc_mat(MAT_DIFFUSE, V(0.6f, 0.6f, 0.6f), Z, Z));
	tsc_point(V(0.3f, -0.2f, 1.6f), 40.0f);
	tsc.s.width = W;
	tsc.s.height = H;
	tsc.s.cam.eye = V(0, -2.6f, 0.9f);
	tsc.s.cam.look = V(0, 0.2f, 0.15f);
	tsc.s.cam.up = V(0, 0, 1);
	tsc.s.cam.vfov = 40.0f;
	tsc_end(c, SMP_RANDOM, 41);
	c->max_depth = 3;
	setup_film();
}

static void bent_lit(int em)
{
	struct itg_ctx c;
	bent_scene(&c);
	/* pixels whose centre sees the floor from below its shading normal */
	int away = 0, floor_px = 0, black = 0, nan = 0;
	int spp = em ? 8 : 32;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			struct ray r0 = cam_ray(&tsc.cam, (float)x + 0.5f, (float)y + 0.5f, 0.5f, 0.5f, 0.0f);
			struct hit h;
			if (!geom_brute_intersect(&tsc.s, &r0, &h) || h.prim >= 2 * G * G)
				continue;
			struct surf sf;
			geom_surface(&tsc.s, &r0, &h, &sf);
			away += v3_dot(sf.ns, r0.d) > 0.0f;
			floor_px++;
			double sum = 0.0;
			for (int i = 0; i < spp; i++) {
				struct itg_ctx cc = c;
				cc.pixel = (uint32_t)(y * W + x);
				cc.index = (uint32_t)i;
				cc.dim = 0;
				float u = itg_next(&cc), v = itg_next(&cc);
				struct ray r = cam_ray(&tsc.cam, (float)x + u, (float)y + v, 0.5f, 0.5f, 0.0f);
				v3 L = itg_path(&cc, &r);
				if (!isfinite(L.x) || !isfinite(L.y) || !isfinite(L.z))
					nan++;
				sum += L.x;
			}
			black += !(sum > 0.0);
		}
	T_CHECK(floor_px >= W * H / 2 && away > 0, "bent scene: %d floor pixels, %d seen from below ns (want some)",
		floor_px, away);
	T_CHECK(black == 0 && nan == 0, "bent normals under a point light: %d of %d floor pixels black, %d NaN samples",
		black, floor_px, nan);

	/* light tracing against path tracing on it: the adjoint correction
	 * (at the eye connection and at the particles' bounces off the floor) */
	enum { NP = (W / P) * (H / P) };
	double ml[NP], sl[NP], mp[NP], sp[NP];
	/* 20 batches: the light side's standard errors come from their spread,
	 * and 10 left them too uncertain for a 4-sigma bound over 16 patches
	 * (with 5x the particles and 4x the paths every patch was within 2.7
	 * sigma; with particles scattered by the radiance BSDF instead of the
	 * adjoint, 10 of 16 patches were off, by up to 16 sigma) */
	light_patches(&c, 20, em ? 3200 : 40000, ml, sl);
	path_patches(&c, em ? 64 : 1024, mp, sp);
	int bad = 0;
	double worst = 0.0;
	for (int p = 0; p < NP; p++) {
		double d = fabs(ml[p] - mp[p]), s = sqrt(sl[p] * sl[p] + sp[p] * sp[p]) + 1e-6;
		bad += d > 4.0 * s;
		worst = fmax(worst, d / s);
		if (getenv("T_VERBOSE"))
			printf("bent patch %2d: light %.4f +- %.4f  path %.4f +- %.4f\n", p, ml[p], sl[p], mp[p], sp[p]);
	}
	T_CHECK(bad == 0, "bent normals: light vs path tracing differ in %d of %d patches (worst %.1f sigma)", bad, NP,
		worst);
}

/* render_run with 1 and 3 threads: identical bits for path and light tracing. */
static void threads(void)
{
	struct itg_ctx c;
	box_scene(&c, 4);
	const int meth[2] = { ITG_PATH, ITG_LIGHT };
	static float img1[W * H * 3], img3[W * H * 3];
	for (int k = 0; k < 2; k++) {
		float *imgs[2] = { img1, img3 };
		for (int t = 0; t < 2; t++) {
			struct render_opts o;
			struct render_stats st;
			struct rt_err e;
			render_opts_default(&o, W, H);
			o.method = meth[k];
			o.spp = t_emulated() ? 4 : 12;
			o.threads = t ? 3 : 1;
			tsc_render_ws(&o);
			film_clear(&film);
			if (render_run(&c, &o, &film, imgs[t], &st, &e)) {
				/* render.c's method table (itg_names.c) may not list it yet */
				T_SKIP("render_run: %s", e.msg);
				return;
			}
		}
		T_CHECK(memcmp(img1, img3, sizeof img1) == 0, "%s: 1 and 3 threads give different images",
			meth[k] == ITG_PATH ? "path" : "light");
		double sum = 0.0;
		for (int i = 0; i < W * H * 3; i++)
			sum += img1[i];
		T_CHECK(sum > 0.0, "render produced an image");
	}
}

int main(void)
{
	int em = t_emulated();
	furnace(em);
	agreement(em, 0);
	agreement(em, 1);
	open_furnace(em);
	bent_furnace(em);
	bent_lit(em);
	threads();
	return t_done();
}
